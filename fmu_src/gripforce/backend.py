"""Math backends: the same equations run on floats (inside the FMU) or numpy arrays (offline).

A backend supplies the few functions that differ between scalars and arrays. The scalar one
uses only the standard library, so the FMU needs nothing beyond the Python it runs in.
"""

from __future__ import annotations

import math


class Backend:
    """Scalar backend on Python floats (stdlib ``math``)."""

    sin = staticmethod(math.sin)
    cos = staticmethod(math.cos)
    sqrt = staticmethod(math.sqrt)
    acos = staticmethod(math.acos)
    hypot = staticmethod(math.hypot)

    @staticmethod
    def where(condition, if_true, if_false):
        return if_true if condition else if_false

    @staticmethod
    def logical_and(a, b):
        return a and b

    @staticmethod
    def logical_or(a, b):
        return a or b

    @staticmethod
    def maximum(a, b):
        return a if a >= b else b

    @staticmethod
    def minimum(a, b):
        return a if a <= b else b

    @staticmethod
    def abs(a):
        return -a if a < 0.0 else a

    @staticmethod
    def sign(a):
        return 1.0 if a > 0.0 else (-1.0 if a < 0.0 else 0.0)

    @staticmethod
    def clip(a, low, high):
        return low if a < low else (high if a > high else a)


SCALAR = Backend()


def numpy_backend():
    """Backend on numpy arrays, element-wise; imported lazily so the FMU never needs numpy."""
    import numpy as np

    class NumpyBackend(Backend):
        sin = staticmethod(np.sin)
        cos = staticmethod(np.cos)
        sqrt = staticmethod(np.sqrt)
        acos = staticmethod(np.arccos)
        hypot = staticmethod(np.hypot)
        where = staticmethod(np.where)
        logical_and = staticmethod(np.logical_and)
        logical_or = staticmethod(np.logical_or)
        maximum = staticmethod(np.maximum)
        minimum = staticmethod(np.minimum)
        abs = staticmethod(np.abs)
        sign = staticmethod(np.sign)
        clip = staticmethod(np.clip)

    return NumpyBackend()
