"""Small dense linear algebra on nested lists whose entries are floats or numpy arrays.

Only element-wise arithmetic is used, so one code path serves the FMU (floats) and the
vectorised offline estimator (arrays of samples). Sizes are small (m <= 3 task rows).
"""

from __future__ import annotations

import math

from .backend import Backend


def transpose(a: list[list]) -> list[list]:
    return [list(column) for column in zip(*a)]


def matmul(a: list[list], b: list[list]) -> list[list]:
    b_columns = transpose(b)
    return [[sum(x * y for x, y in zip(row, column)) for column in b_columns] for row in a]


def matvec(a: list[list], v: list) -> list:
    return [sum(x * y for x, y in zip(row, v)) for row in a]


def gram(a: list[list]) -> list[list]:
    """A A^T (m x m, symmetric)."""
    m = len(a)
    g = [[0.0] * m for _ in range(m)]
    for i in range(m):
        for j in range(i, m):
            g[i][j] = g[j][i] = sum(x * y for x, y in zip(a[i], a[j]))
    return g


def det_symmetric(s: list[list]):
    """Determinant of a 1x1, 2x2 or 3x3 matrix."""
    m = len(s)
    if m == 1:
        return s[0][0]
    if m == 2:
        return s[0][0] * s[1][1] - s[0][1] * s[1][0]
    if m == 3:
        return (
            s[0][0] * (s[1][1] * s[2][2] - s[1][2] * s[2][1])
            - s[0][1] * (s[1][0] * s[2][2] - s[1][2] * s[2][0])
            + s[0][2] * (s[1][0] * s[2][1] - s[1][1] * s[2][0])
        )
    raise NotImplementedError(f"determinant of a {m}x{m} matrix: only m <= 3 is implemented")


def inverse_symmetric(s: list[list]) -> list[list]:
    """Inverse of a symmetric positive-definite 1x1, 2x2 or 3x3 matrix (adjugate / det)."""
    m = len(s)
    det = det_symmetric(s)
    if m == 1:
        return [[1.0 / det]]
    if m == 2:
        return [[s[1][1] / det, -s[0][1] / det], [-s[1][0] / det, s[0][0] / det]]
    if m == 3:
        cof = [
            [
                s[(i + 1) % 3][(j + 1) % 3] * s[(i + 2) % 3][(j + 2) % 3]
                - s[(i + 1) % 3][(j + 2) % 3] * s[(i + 2) % 3][(j + 1) % 3]
                for j in range(3)
            ]
            for i in range(3)
        ]
        return [[cof[j][i] / det for j in range(3)] for i in range(3)]
    raise NotImplementedError(f"inverse of a {m}x{m} matrix: only m <= 3 is implemented")


def min_eigenvalue_symmetric(s: list[list], xp: Backend):
    """Smallest eigenvalue of a symmetric 1x1, 2x2 or 3x3 matrix (closed form).

    2x2: mean - sqrt(half-difference^2 + off^2). 3x3: the trigonometric method of
    O. K. Smith, "Eigenvalues of a symmetric 3x3 matrix", Comm. ACM 4(4), 1961.
    """
    m = len(s)
    if m == 1:
        return s[0][0]
    if m == 2:
        mean = 0.5 * (s[0][0] + s[1][1])
        half_diff = 0.5 * (s[0][0] - s[1][1])
        return mean - xp.sqrt(half_diff * half_diff + s[0][1] * s[0][1])
    if m == 3:
        off = s[0][1] * s[0][1] + s[0][2] * s[0][2] + s[1][2] * s[1][2]
        mean = (s[0][0] + s[1][1] + s[2][2]) / 3.0
        spread = (s[0][0] - mean) ** 2 + (s[1][1] - mean) ** 2 + (s[2][2] - mean) ** 2 + 2.0 * off
        p = xp.sqrt(spread / 6.0)
        is_isotropic = p <= 1e-300
        p_safe = xp.where(is_isotropic, 1.0, p)
        b = [[(s[i][j] - (mean if i == j else 0.0)) / p_safe for j in range(3)] for i in range(3)]
        half_det = xp.clip(0.5 * det_symmetric(b), -1.0, 1.0)
        phi = xp.acos(half_det) / 3.0
        smallest = mean + 2.0 * p * xp.cos(phi + 2.0 * math.pi / 3.0)
        return xp.where(is_isotropic, mean, smallest)
    raise NotImplementedError(f"eigenvalues of a {m}x{m} matrix: only m <= 3 is implemented")
