"""Math backends: the same equations run on floats (inside the FMU) or numpy arrays (offline).

A backend supplies the few functions that differ between scalars and arrays. The scalar one
uses only the standard library, so the FMU needs nothing beyond the Python it runs in.

Arithmetic (``+ - * /``), comparisons, ``abs()`` and the element-wise logical operators ``&``
and ``|`` on comparison results are written as plain Python operators in the equations: they
mean the same on floats/bools and on numpy arrays, and cost no function call on the scalar
path. Everything else goes through the backend.

Both backends round identically: numpy's element-wise ``+ - * / sqrt`` are IEEE-754 correctly
rounded like Python floats, and its float64 ``sin``/``cos`` call the same libm as ``math``.
``hypot`` and ``acos`` are not bit-identical between the two (1 ulp); the estimator uses
``sqrt(x*x + y*y)`` for norms so that the FMU and the offline path agree to the last bit.

The third backend, :class:`TracingBackend`, runs the same equations once on symbolic values
and records every floating-point operation, in order, as straight-line Python (one function per
arm and parameter structure, the parameter values being arguments): that code computes exactly
what the scalar backend computes (same operations, same order, same rounding) without the
interpreter overhead of loops, lists and calls. The FMU steps with it; it is generated from the
one source of the equations, never written by hand.
"""

from __future__ import annotations

import math
from typing import Sequence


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
    def where_else(condition, if_true, otherwise):
        """``where(condition, if_true, otherwise())``, calling ``otherwise`` only if it is needed.

        ``otherwise`` is a callable without arguments; its result is used where ``condition``
        is false. The result is the same as the eager select, only the work differs.
        """
        return if_true if condition else otherwise()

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

    largest = staticmethod(max)
    """Element-wise maximum of a sequence of at least one value (``largest([a, b, c])``)."""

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

_NUMPY_BACKEND = None


def numpy_backend():
    """Backend on numpy arrays, element-wise; imported lazily so the FMU never needs numpy."""
    global _NUMPY_BACKEND
    if _NUMPY_BACKEND is not None:
        return _NUMPY_BACKEND
    import numpy as np

    def where_else(condition, if_true, otherwise):
        condition = np.asarray(condition)
        if condition.all():
            return np.where(condition, if_true, if_true)
        return np.where(condition, if_true, otherwise())

    def _reduce(ufunc, values):
        """ufunc folded over ``values`` (scalars or arrays), in place on one fresh result array."""
        values = list(values)
        shape = np.broadcast_shapes(*(np.shape(v) for v in values))
        result = np.empty(shape)
        result[...] = values[0]
        for value in values[1:]:
            ufunc(result, value, out=result)
        return result

    def largest(values):
        return _reduce(np.maximum, values)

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

    NumpyBackend.where_else = staticmethod(where_else)
    NumpyBackend.largest = staticmethod(largest)
    _NUMPY_BACKEND = NumpyBackend()
    return _NUMPY_BACKEND


# --- Tracing: the equations as straight-line scalar code ------------------------------------------

_INF = float("inf")


def _literal(value) -> str:
    """Python source for a constant, such that eval(source) == value bit for bit."""
    if isinstance(value, bool):
        return "True" if value else "False"
    if isinstance(value, int):
        return repr(value) if value >= 0 else f"({value!r})"
    if isinstance(value, float):
        if value != value:
            return "_nan"
        if value in (_INF, -_INF):
            return "_inf" if value > 0 else "(-_inf)"
        text = repr(value)
        return f"({text})" if text.startswith("-") else text
    raise TypeError(f"cannot trace a constant of type {type(value).__name__}: {value!r}")


class Traced:
    """A value of the traced computation: the name of a local variable in the generated code.

    Arithmetic, comparisons, ``abs()``, ``&`` and ``|`` record one operation each. Using a traced
    value as a Python truth value raises: a data-dependent branch must go through the backend
    (``where``, ``where_else``), or the generated code could not reproduce it.
    """

    __slots__ = ("tape", "name")

    def __init__(self, tape: "Tape", name: str):
        self.tape, self.name = tape, name

    def __bool__(self):
        raise TypeError("a traced value was used as a Python truth value: branch with the backend's where()")

    def __abs__(self):
        return self.tape.record(f"abs({self.name})")

    def __neg__(self):
        return self.tape.record(f"-{self.name}")

    def __pos__(self):
        return self


def _source(value) -> str:
    return value.name if isinstance(value, Traced) else _literal(value)


def _binary(symbol: str):
    def forward(self, other):
        if isinstance(other, (list, tuple, dict)):
            return NotImplemented
        return self.tape.record(f"{self.name} {symbol} {_source(other)}")

    def reflected(self, other):
        if isinstance(other, (list, tuple, dict)):
            return NotImplemented
        return self.tape.record(f"{_literal(other)} {symbol} {self.name}")

    return forward, reflected


for _symbol, _names in {"+": ("add", "radd"), "-": ("sub", "rsub"), "*": ("mul", "rmul"),
                        "/": ("truediv", "rtruediv"), "&": ("and", "rand"), "|": ("or", "ror")}.items():
    _forward, _reflected = _binary(_symbol)
    setattr(Traced, f"__{_names[0]}__", _forward)
    setattr(Traced, f"__{_names[1]}__", _reflected)
for _symbol, _name in {"<": "lt", "<=": "le", ">": "gt", ">=": "ge", "==": "eq", "!=": "ne"}.items():
    setattr(Traced, f"__{_name}__", _binary(_symbol)[0])
Traced.__hash__ = None


class Tape:
    """The recorded operations: one line of Python per operation, identical ones recorded once."""

    def __init__(self):
        self.lines: list[str] = []
        self.scopes: list[dict] = [{}]
        self.count = 0

    def new_name(self) -> str:
        self.count += 1
        return f"v{self.count}"

    def input(self, name: str) -> Traced:
        return Traced(self, name)

    def emit(self, line: str):
        self.lines.append("    " * len(self.scopes) + line)

    def record(self, expression: str) -> Traced:
        for scope in reversed(self.scopes):
            found = scope.get(expression)
            if found is not None:
                return found
        value = Traced(self, self.new_name())
        self.emit(f"{value.name} = {expression}")
        self.scopes[-1][expression] = value
        return value

    def function(self, name: str, arguments: dict, results: Sequence):
        """Compile the tape into ``name(*arguments)`` returning the tuple ``results``.

        ``arguments`` maps each argument name to the traced names it unpacks into (a sequence
        argument) or to one traced name (a scalar argument).
        """
        header = [f"def {name}({', '.join(arguments)}):"]
        for argument, names in arguments.items():
            if isinstance(names, str):
                header.append(f"    {names} = {argument}")
            else:
                header.append(f"    {', '.join(names)}{',' if len(names) == 1 else ''} = {argument}")
        body = [f"    return ({', '.join(_source(r) for r in results)}{',' if len(results) == 1 else ''})"]
        source = "\n".join(header + self.lines + body) + "\n"
        namespace = {"_sin": math.sin, "_cos": math.cos, "_sqrt": math.sqrt, "_acos": math.acos,
                     "_hypot": math.hypot, "_max": max, "_inf": _INF, "_nan": float("nan")}
        exec(compile(source, f"<traced {name}>", "exec"), namespace)
        function = namespace[name]
        function.source = source
        return function


def _call(tape_of, symbol: str, scalar):
    def apply(*args):
        tape = tape_of(args)
        if tape is None:
            return scalar(*args)
        return tape.record(f"{symbol}({', '.join(_source(a) for a in args)})")
    return staticmethod(apply)


def _tape_of(values):
    for value in values:
        if isinstance(value, Traced):
            return value.tape
    return None


class TracingBackend(Backend):
    """Backend that records the scalar backend's operations on :class:`Traced` values.

    Operations on constants only are evaluated at once, by the scalar backend itself; every
    other one records the very expression the scalar backend evaluates, so the generated code
    and the scalar path agree bit for bit.
    """

    sin = _call(_tape_of, "_sin", math.sin)
    cos = _call(_tape_of, "_cos", math.cos)
    sqrt = _call(_tape_of, "_sqrt", math.sqrt)
    acos = _call(_tape_of, "_acos", math.acos)
    hypot = _call(_tape_of, "_hypot", math.hypot)

    @staticmethod
    def where(condition, if_true, if_false):
        if not isinstance(condition, Traced):
            return if_true if condition else if_false
        return condition.tape.record(f"({_source(if_true)} if {condition.name} else {_source(if_false)})")

    @staticmethod
    def where_else(condition, if_true, otherwise):
        if not isinstance(condition, Traced):
            return if_true if condition else otherwise()
        tape = condition.tape
        result = Traced(tape, tape.new_name())
        tape.emit(f"if {condition.name}:")
        tape.scopes.append({})
        tape.emit(f"{result.name} = {_source(if_true)}")
        tape.scopes.pop()
        tape.emit("else:")
        tape.scopes.append({})
        value = otherwise()
        tape.emit(f"{result.name} = {_source(value)}")
        tape.scopes.pop()
        return result

    @staticmethod
    def logical_and(a, b):
        tape = _tape_of((a, b))
        return (a and b) if tape is None else tape.record(f"({_source(a)} and {_source(b)})")

    @staticmethod
    def logical_or(a, b):
        tape = _tape_of((a, b))
        return (a or b) if tape is None else tape.record(f"({_source(a)} or {_source(b)})")

    @staticmethod
    def maximum(a, b):
        tape = _tape_of((a, b))
        if tape is None:
            return Backend.maximum(a, b)
        a, b = _source(a), _source(b)
        return tape.record(f"({a} if {a} >= {b} else {b})")

    @staticmethod
    def minimum(a, b):
        tape = _tape_of((a, b))
        if tape is None:
            return Backend.minimum(a, b)
        a, b = _source(a), _source(b)
        return tape.record(f"({a} if {a} <= {b} else {b})")

    @staticmethod
    def largest(values):
        values = list(values)
        tape = _tape_of(values)
        if tape is None:
            return max(values)
        return tape.record(f"_max({', '.join(_source(v) for v in values)})")

    @staticmethod
    def abs(a):
        if not isinstance(a, Traced):
            return Backend.abs(a)
        return a.tape.record(f"(-{a.name} if {a.name} < 0.0 else {a.name})")

    @staticmethod
    def sign(a):
        if not isinstance(a, Traced):
            return Backend.sign(a)
        return a.tape.record(f"(1.0 if {a.name} > 0.0 else (-1.0 if {a.name} < 0.0 else 0.0))")

    @staticmethod
    def clip(a, low, high):
        if not isinstance(a, Traced):
            return Backend.clip(a, low, high)
        low, high = _literal(low), _literal(high)
        return a.tape.record(f"({low} if {a.name} < {low} else ({high} if {a.name} > {high} else {a.name}))")
