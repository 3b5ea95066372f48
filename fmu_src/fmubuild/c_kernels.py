"""Translate the traced estimator functions to C and compile them for the FMU (build time).

``estimator.compile_estimate`` generates straight-line Python (``f.source``). :func:`translate`
turns that source into a C function that performs the same IEEE double operations in the same
order, so that, compiled without value-changing optimisations (``-ffp-contract=off``, no
fast-math, SSE2 doubles on x86-64), it returns the same bits. Where Python would raise (division
by zero, ``math.sqrt`` of a negative number, ``math.acos`` outside [-1, 1], ``math.sin`` or
``math.cos`` of an infinity) the C function returns 1 instead of 0, and the caller
(``gripforce.native_kernel``) re-runs the Python function, which then raises as it always did.

Anything the translator does not know (another operation, a value whose type Python decides at
run time, ``math.hypot``, which CPython computes with its own algorithm) raises
:class:`NotTranslatable`: the FMU then steps with the Python function for that structure.
:func:`build_kernels` writes one shared library with a kernel per parameter structure and an
index keyed by the SHA-256 of the Python source the kernel was translated from.
"""
from __future__ import annotations

import ast
import json
import tempfile
from dataclasses import dataclass
from pathlib import Path

from gripforce.native_kernel import CONSTANT_ARGUMENTS, INDEX_NAME, LIBRARY_NAME, source_key

from .native_loading import find_cc, run_tool

C_FLAGS = ["-std=c99", "-O2", "-fPIC", "-shared", "-ffp-contract=off", "-fno-fast-math",
           "-fexcess-precision=standard", "-fno-associative-math"]
"""No contraction into FMA, no reassociation: every operation rounds as in Python."""

PRELUDE = """#include <math.h>
#include <stdlib.h>

static double gf_div(double a, double b, int *err) { if (b == 0.0) *err = 1; return a / b; }
static double gf_sqrt(double a, int *err) { if (a < 0.0) *err = 1; return sqrt(a); }
static double gf_acos(double a, int *err) { if (a > 1.0 || a < -1.0) *err = 1; return acos(a); }
static double gf_sin(double a, int *err) { if (isinf(a)) *err = 1; return sin(a); }
static double gf_cos(double a, int *err) { if (isinf(a)) *err = 1; return cos(a); }
static double gf_max2(double a, double b) { return b > a ? b : a; }
"""

_C_TYPES = {"b": "int", "i": "long long", "f": "double"}
_COMPARISONS = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==", ast.NotEq: "!="}
_ARITHMETIC = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*"}
_BITWISE = {ast.BitAnd: "&", ast.BitOr: "|"}
_CHECKED_CALLS = {"_sqrt": "gf_sqrt", "_acos": "gf_acos", "_sin": "gf_sin", "_cos": "gf_cos"}


class NotTranslatable(ValueError):
    """The traced source uses something the C translation cannot reproduce bit for bit."""


@dataclass(frozen=True)
class Kernel:
    """One translated function: C source, and what the loader needs to call it."""

    name: str
    c_source: str
    arguments: list
    """[(argument name, count or None for a scalar)] in the Python function's order."""
    output_types: str
    """One letter per result: 'f' float, 'i' int, 'b' bool (the Python types of the results)."""


def _c_double(value: float) -> str:
    if value != value:
        return "NAN"
    if value in (float("inf"), float("-inf")):
        return "INFINITY" if value > 0 else "(-INFINITY)"
    return f"({value.hex()})"


class _Translator:
    def __init__(self):
        self.types: dict[str, str] = {}
        self.order: list[str] = []

    def declare(self, name: str, kind: str):
        known = self.types.get(name)
        if known is None:
            self.types[name] = kind
            self.order.append(name)
        elif known != kind:
            raise NotTranslatable(f"{name} is {known} on one branch and {kind} on the other")

    def expression(self, node) -> tuple[str, str]:
        """(C expression, type letter) of a Python expression node."""
        if isinstance(node, ast.Name):
            if node.id == "_inf":
                return "INFINITY", "f"
            if node.id == "_nan":
                return "NAN", "f"
            if node.id not in self.types:
                raise NotTranslatable(f"unknown name {node.id}")
            return node.id, self.types[node.id]
        if isinstance(node, ast.Constant):
            value = node.value
            if isinstance(value, bool):
                return ("1" if value else "0"), "b"
            if isinstance(value, int):
                return f"{value}LL", "i"
            if isinstance(value, float):
                return _c_double(value), "f"
            raise NotTranslatable(f"constant {value!r}")
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            operand, kind = self.expression(node.operand)
            return f"(-{self._as(operand, kind, 'i' if kind == 'b' else kind)})", ("i" if kind == "b" else kind)
        if isinstance(node, ast.BinOp):
            return self._binary(node)
        if isinstance(node, ast.Compare):
            if len(node.ops) != 1 or type(node.ops[0]) not in _COMPARISONS:
                raise NotTranslatable("chained or unknown comparison")
            left, left_kind = self.expression(node.left)
            right, right_kind = self.expression(node.comparators[0])
            if "f" in (left_kind, right_kind):
                left, right = self._as(left, left_kind, "f"), self._as(right, right_kind, "f")
            return f"({left} {_COMPARISONS[type(node.ops[0])]} {right})", "b"
        if isinstance(node, ast.IfExp):
            test, _ = self.expression(node.test)
            body, body_kind = self.expression(node.body)
            other, other_kind = self.expression(node.orelse)
            if body_kind != other_kind:
                raise NotTranslatable(f"conditional of {body_kind} and {other_kind}: Python picks the type at run time")
            return f"({test} ? {body} : {other})", body_kind
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
            return self._call(node.func.id, [self.expression(a) for a in node.args])
        raise NotTranslatable(f"expression {ast.dump(node)[:80]}")

    @staticmethod
    def _as(expression: str, kind: str, wanted: str) -> str:
        return expression if kind == wanted else f"(({_C_TYPES[wanted]}){expression})"

    def _binary(self, node: ast.BinOp) -> tuple[str, str]:
        left, left_kind = self.expression(node.left)
        right, right_kind = self.expression(node.right)
        op = type(node.op)
        if op in _BITWISE:
            if "f" in (left_kind, right_kind):
                raise NotTranslatable("& or | on a float")
            kind = "b" if left_kind == right_kind == "b" else "i"
            return f"({self._as(left, left_kind, kind)} {_BITWISE[op]} {self._as(right, right_kind, kind)})", kind
        if op is ast.Div:
            return f"gf_div({self._as(left, left_kind, 'f')}, {self._as(right, right_kind, 'f')}, &err)", "f"
        if op in _ARITHMETIC:
            kind = "f" if "f" in (left_kind, right_kind) else "i"
            return f"({self._as(left, left_kind, kind)} {_ARITHMETIC[op]} {self._as(right, right_kind, kind)})", kind
        raise NotTranslatable(f"operator {op.__name__}")

    def _call(self, name: str, arguments: list[tuple[str, str]]) -> tuple[str, str]:
        if name == "abs" and len(arguments) == 1:
            value, kind = arguments[0]
            return (f"fabs({value})", "f") if kind == "f" else (f"llabs({self._as(value, kind, 'i')})", "i")
        if name in _CHECKED_CALLS and len(arguments) == 1:
            value, kind = arguments[0]
            return f"{_CHECKED_CALLS[name]}({self._as(value, kind, 'f')}, &err)", "f"
        if name == "_max" and len(arguments) >= 2:
            if any(kind != "f" for _, kind in arguments):
                raise NotTranslatable("max over non-floats")
            result = arguments[0][0]
            for value, _ in arguments[1:]:  # builtins.max: the first item larger than all before it
                result = f"gf_max2({result}, {value})"
            return result, "f"
        raise NotTranslatable(f"call {name}() with {len(arguments)} argument(s)")

    def statements(self, nodes, indent: str) -> list[str]:
        lines = []
        for node in nodes:
            if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
                value, kind = self.expression(node.value)
                self.declare(node.targets[0].id, kind)
                lines.append(f"{indent}{node.targets[0].id} = {value};")
            elif isinstance(node, ast.If):
                test, _ = self.expression(node.test)
                lines.append(f"{indent}if ({test}) {{")
                lines += self.statements(node.body, indent + "    ")
                lines.append(f"{indent}}} else {{")
                lines += self.statements(node.orelse, indent + "    ")
                lines.append(f"{indent}}}")
            else:
                raise NotTranslatable(f"statement {ast.dump(node)[:80]}")
        return lines


def translate(python_source: str, name: str) -> Kernel:
    """C for the traced function in ``python_source``: ``int name(const double *step,
    const double *constant, double *out)``, 0 on success, 1 where Python would raise.

    ``step`` holds the arguments not in ``CONSTANT_ARGUMENTS`` flattened in order, ``constant``
    the others (parameter values and geometry, copied only when they change).
    """
    function = ast.parse(python_source).body[0]
    if not isinstance(function, ast.FunctionDef):
        raise NotTranslatable("not a function definition")
    translator = _Translator()
    arguments = [a.arg for a in function.args.args]
    unpacked: dict[str, list[str] | str] = {}
    body = list(function.body)
    while body and isinstance(body[0], ast.Assign) and isinstance(body[0].value, ast.Name) \
            and body[0].value.id in arguments and body[0].value.id not in unpacked:
        statement = body.pop(0)
        target = statement.targets[0]
        unpacked[statement.value.id] = [e.id for e in target.elts] if isinstance(target, ast.Tuple) else target.id
    if set(unpacked) != set(arguments):
        raise NotTranslatable(f"arguments {sorted(set(arguments) - set(unpacked))} are not unpacked first")
    result = body.pop() if body else None
    if not isinstance(result, ast.Return) or not isinstance(result.value, ast.Tuple):
        raise NotTranslatable("the function does not end by returning a tuple")
    header, offsets = [], {"step": 0, "constant": 0}
    layout = []
    for argument in arguments:
        names = unpacked[argument]
        array = "constant" if argument in CONSTANT_ARGUMENTS else "step"
        for local in ([names] if isinstance(names, str) else names):
            translator.declare(local, "f")
            header.append(f"    {local} = {array}[{offsets[array]}];")
            offsets[array] += 1
        layout.append([argument, None if isinstance(names, str) else len(names)])
    lines = translator.statements(body, "    ")
    outputs, output_types = [], ""
    for index, element in enumerate(result.value.elts):
        value, kind = translator.expression(element)
        outputs.append(f"    out[{index}] = (double){value};")
        output_types += kind
    declarations = [f"    {_C_TYPES[translator.types[v]]} {v};" for v in translator.order]
    c_source = "\n".join([
        f"int {name}(const double *step, const double *constant, double *out)", "{",
        "    int err = 0;", *declarations, *header, *lines,
        "    if (err) return 1;", *outputs, "    return 0;", "}", ""])
    return Kernel(name, c_source, layout, output_types)


def compile_library(kernels: list[Kernel], output: Path) -> None:
    """Compile ``kernels`` into the shared library ``output`` with the system C compiler."""
    with tempfile.TemporaryDirectory(prefix="gripforce_kernels_") as work:
        c_file = Path(work) / "kernels.c"
        c_file.write_text(PRELUDE + "\n" + "\n".join(k.c_source for k in kernels))
        run_tool([find_cc(), *C_FLAGS, str(c_file), "-o", str(output), "-lm"])


def build_kernels(functions: list, folder: Path) -> list[Path]:
    """Translate the traced ``functions`` (each with ``.source``) and write ``LIBRARY_NAME`` and
    ``INDEX_NAME`` into ``folder``; returns the two paths. Untranslatable ones are left out."""
    kernels, skipped = {}, []
    for function in functions:
        key = source_key(function.source)
        if key in kernels:
            continue
        try:
            kernels[key] = translate(function.source, f"gf_kernel_{len(kernels)}")
        except NotTranslatable as reason:
            skipped.append(str(reason))
    library, index = folder / LIBRARY_NAME, folder / INDEX_NAME
    compile_library(list(kernels.values()), library)
    index.write_text(json.dumps({
        "library": LIBRARY_NAME,
        "kernels": {key: {"symbol": k.name, "arguments": k.arguments, "output_types": k.output_types}
                    for key, k in kernels.items()},
        "not_translated": skipped,
    }, indent=1) + "\n")
    return [library, index]
