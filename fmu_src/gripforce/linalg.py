"""Small dense linear algebra on nested lists whose entries are floats or numpy arrays.

Only element-wise arithmetic is used, so one code path serves the FMU (floats) and the
vectorised offline estimator (arrays of samples). Sizes are small (m <= 3 task rows, n joints):
the m x m operations are written out in closed form for m = 1, 2, 3 and products have unrolled
forms for the sizes that occur. On the scalar path (inside the FMU) the interpreter overhead of
a generic loop or comprehension costs several times the arithmetic, so the hot functions use
plain loops and locals rather than comprehensions.
"""

from __future__ import annotations

import math
from itertools import combinations

from .backend import Backend


def transpose(a: list[list]) -> list[list]:
    return [list(column) for column in zip(*a)]


def dot(a, b):
    """sum_k a_k b_k of two equally long sequences (left to right)."""
    n = len(a)
    if n == 3:
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    if n == 2:
        return a[0] * b[0] + a[1] * b[1]
    total = a[0] * b[0]
    for k in range(1, n):
        total = total + a[k] * b[k]
    return total


def matmul(a: list[list], b: list[list]) -> list[list]:
    """a b for a (m x k) and b (k x n)."""
    k = len(b)
    result = []
    if k == 2:
        b0, b1 = b
        for r0, r1 in a:
            row = []
            for x, y in zip(b0, b1):
                row.append(r0 * x + r1 * y)
            result.append(row)
        return result
    if k == 3:
        b0, b1, b2 = b
        for r0, r1, r2 in a:
            row = []
            for x, y, z in zip(b0, b1, b2):
                row.append(r0 * x + r1 * y + r2 * z)
            result.append(row)
        return result
    b_columns = transpose(b)
    for a_row in a:
        row = []
        for column in b_columns:
            row.append(dot(a_row, column))
        result.append(row)
    return result


def matvec(a: list[list], v: list) -> list:
    result = []
    for row in a:
        result.append(dot(row, v))
    return result


def gram(a: list[list]) -> list[list]:
    """A A^T (m x m, symmetric)."""
    m = len(a)
    if m == 2:
        r0, r1 = a
        g01 = dot(r0, r1)
        return [[dot(r0, r0), g01], [g01, dot(r1, r1)]]
    g = [[0.0] * m for _ in range(m)]
    for i in range(m):
        for j in range(i, m):
            g[i][j] = g[j][i] = dot(a[i], a[j])
    return g


def add_to_diagonal(s: list[list], shift) -> list[list]:
    """S + shift I."""
    if len(s) == 2:
        (a, b), (c, d) = s
        return [[a + shift, b], [c, d + shift]]
    return [[x + shift if i == j else x for j, x in enumerate(row)] for i, row in enumerate(s)]


_SUBSETS: dict = {}


def _column_subsets(n: int, m: int) -> tuple:
    key = (n, m)
    subsets = _SUBSETS.get(key)
    if subsets is None:
        subsets = _SUBSETS[key] = tuple(combinations(range(n), m))
    return subsets


def gram_determinant(a: list[list]):
    """det(A A^T) of an m x n matrix (m <= 3) by the Cauchy-Binet formula.

    det(A A^T) = sum over the m-column subsets S of det(A_S)^2. Unlike the determinant of the
    formed Gram matrix it does not cancel near rank deficiency: each minor has an absolute
    error of about eps |A|^m, so sqrt(det) (the product of the singular values: the
    manipulability, the smallest singular value times the others) keeps that accuracy,
    where det(A A^T) expanded loses half the digits. Zero if m > n.
    """
    m, n = len(a), len(a[0])
    if m == 1:
        return dot(a[0], a[0])
    total = None
    if m == 2:
        r0, r1 = a
        for i, j in _column_subsets(n, 2):
            minor = r0[i] * r1[j] - r0[j] * r1[i]
            total = minor * minor if total is None else total + minor * minor
    elif m == 3:
        for cols in _column_subsets(n, 3):
            minor = det_symmetric([[row[c] for c in cols] for row in a])
            total = minor * minor if total is None else total + minor * minor
    else:
        raise NotImplementedError(f"Gram determinant of a {m}-row matrix: only m <= 3 is implemented")
    return 0.0 * a[0][0] if total is None else total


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


def det_shifted_symmetric(s: list[list], det, shift):
    """det(S + shift I) of a symmetric 1x1, 2x2 or 3x3 S whose determinant ``det`` is known.

    The characteristic-polynomial expansion det + shift c_{m-1} + ... + shift^m (c_k the sums of
    the principal k x k minors) keeps the accuracy of ``det`` (e.g. from
    :func:`gram_determinant`) where S + shift I, formed and expanded, would cancel.
    """
    m = len(s)
    if m == 1:
        return det + shift
    if m == 2:
        return det + shift * (s[0][0] + s[1][1] + shift)
    if m == 3:
        trace = s[0][0] + s[1][1] + s[2][2]
        minors = (s[0][0] * s[1][1] - s[0][1] * s[0][1] + s[0][0] * s[2][2] - s[0][2] * s[0][2]
                  + s[1][1] * s[2][2] - s[1][2] * s[1][2])
        return det + shift * (minors + shift * (trace + shift))
    raise NotImplementedError(f"determinant of a {m}x{m} matrix: only m <= 3 is implemented")


def inverse_symmetric(s: list[list], det=None) -> list[list]:
    """Inverse of a symmetric positive-definite 1x1, 2x2 or 3x3 matrix (adjugate / det).

    ``det``: its determinant, if known more accurately than by expansion (see
    :func:`det_shifted_symmetric`).
    """
    m = len(s)
    if det is None:
        det = det_symmetric(s)
    inv_det = 1.0 / det
    if m == 1:
        return [[inv_det]]
    if m == 2:
        off = -s[0][1] * inv_det
        return [[s[1][1] * inv_det, off], [off, s[0][0] * inv_det]]
    if m == 3:
        (a, b, c), (_, d, e), (_, _, f) = s
        c00, c01, c02 = d * f - e * e, c * e - b * f, b * e - c * d
        c11, c12, c22 = a * f - c * c, b * c - a * e, a * d - b * b
        return [[c00 * inv_det, c01 * inv_det, c02 * inv_det],
                [c01 * inv_det, c11 * inv_det, c12 * inv_det],
                [c02 * inv_det, c12 * inv_det, c22 * inv_det]]
    raise NotImplementedError(f"inverse of a {m}x{m} matrix: only m <= 3 is implemented")


def min_eigenvalue_symmetric(s: list[list], xp: Backend, det=None):
    """Smallest eigenvalue of a symmetric 1x1, 2x2 or 3x3 matrix (closed form).

    2x2: mean - sqrt(half-difference^2 + off^2). 3x3: the trigonometric method of
    O. K. Smith, "Eigenvalues of a symmetric 3x3 matrix", Comm. ACM 4(4), 1961.

    With ``det`` (the determinant, known accurately, e.g. from :func:`gram_determinant`) the
    smallest eigenvalue of a positive semi-definite matrix is taken as det / (product of the
    others): the large eigenvalues are well conditioned, so this avoids the cancellation of
    the closed forms when the smallest one is tiny (near a singular pose).
    """
    m = len(s)
    if m == 1:
        return s[0][0]
    if m == 2:
        mean = 0.5 * (s[0][0] + s[1][1])
        half_diff = 0.5 * (s[0][0] - s[1][1])
        root = xp.sqrt(half_diff * half_diff + s[0][1] * s[0][1])
        if det is None:
            return mean - root
        return det / xp.maximum(mean + root, 1e-300)
    if m == 3:
        off = s[0][1] * s[0][1] + s[0][2] * s[0][2] + s[1][2] * s[1][2]
        mean = (s[0][0] + s[1][1] + s[2][2]) / 3.0
        d0, d1, d2 = s[0][0] - mean, s[1][1] - mean, s[2][2] - mean
        spread = d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * off
        p = xp.sqrt(spread / 6.0)
        is_isotropic = p <= 1e-300
        p_safe = xp.where(is_isotropic, 1.0, p)
        b = [[(s[i][j] - (mean if i == j else 0.0)) / p_safe for j in range(3)] for i in range(3)]
        half_det = xp.clip(0.5 * det_symmetric(b), -1.0, 1.0)
        phi = xp.acos(half_det) / 3.0
        smallest = mean + 2.0 * p * xp.cos(phi + 2.0 * math.pi / 3.0)
        smallest = xp.where(is_isotropic, mean, smallest)
        if det is None:
            return smallest
        largest = mean + 2.0 * p * xp.cos(phi)
        middle = 3.0 * mean - largest - smallest
        refined = det / xp.maximum(largest * middle, 1e-300)
        return xp.where(is_isotropic, mean, xp.minimum(refined, middle))
    raise NotImplementedError(f"eigenvalues of a {m}x{m} matrix: only m <= 3 is implemented")
