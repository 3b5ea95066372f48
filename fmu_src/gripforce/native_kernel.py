"""Step a traced estimator function through its C translation, when the FMU ships one.

``fmubuild.c_kernels`` translates the functions ``estimator.compile_estimate`` generates to C
at build time (same operations, same order, same bits) and ships them in the FMU's resources
as one shared library plus an index keyed by the SHA-256 of each function's Python source.
:func:`accelerated` returns a drop-in replacement for a traced function whose exact source has
a kernel; otherwise, or where the library cannot be loaded (another platform, no library), the
function itself. Stdlib only (ctypes). Where Python would raise, the kernel says so and the
replacement runs the Python function, so errors stay exactly what they were.
"""

from __future__ import annotations

import ctypes
import hashlib
import json
import os
import platform
import sys

LIBRARY_NAME = "gripforce_kernels_linux64.so"
INDEX_NAME = "gripforce_kernels.json"
CONSTANT_ARGUMENTS = ("parameters", "geometry")
"""Arguments copied to the kernel only when they change (parameter values, arm geometry)."""

_LIBRARIES: dict = {}
"""folder -> (ctypes library, index dict), or an error message, once per process."""
_BY_CONTENT: dict = {}
"""SHA-256 of library and index -> (ctypes library, index dict): hosts extract an FMU to a new
folder for every run (FMPy's simulate_fmu), and one loaded copy of the same library serves all."""


def source_key(source: str) -> str:
    """The index key of a traced function: SHA-256 of its Python source."""
    return hashlib.sha256(source.encode("utf-8")).hexdigest()


def _load(folder: str):
    cached = _LIBRARIES.get(folder)
    if cached is None:
        index_path, library_path = os.path.join(folder, INDEX_NAME), os.path.join(folder, LIBRARY_NAME)
        if not (sys.platform.startswith("linux") and platform.machine() == "x86_64"):
            cached = f"no kernel library for {sys.platform}/{platform.machine()}"
        elif not os.path.isfile(index_path):
            cached = f"no {INDEX_NAME} in {folder}"
        else:
            try:
                with open(index_path, "rb") as f:
                    index_bytes = f.read()
                with open(library_path, "rb") as f:
                    content = hashlib.sha256(f.read() + index_bytes).hexdigest()
                cached = _BY_CONTENT.get(content)
                if cached is None:
                    cached = _BY_CONTENT[content] = (ctypes.CDLL(library_path), json.loads(index_bytes))
            except (OSError, ValueError) as error:
                cached = f"cannot load {library_path}: {error}"
        _LIBRARIES[folder] = cached
    return cached


def accelerated(function, folder: str | None):
    """(``function`` or its C-kernel replacement, a sentence saying which and why)."""
    if not folder:
        return function, "Python kernel (no resources folder)"
    loaded = _load(folder)
    if isinstance(loaded, str):
        return function, f"Python kernel ({loaded})"
    library, index = loaded
    entry = index["kernels"].get(source_key(function.source))
    if entry is None:
        return function, "Python kernel (no C translation of this parameter structure)"
    try:
        address = ctypes.cast(getattr(library, entry["symbol"]), ctypes.c_void_p).value
    except AttributeError as error:
        return function, f"Python kernel ({error})"
    try:
        kernel = _wrapper(function, ctypes.PYFUNCTYPE(ctypes.c_int)(address), entry["arguments"],
                          entry["output_types"])
    except ValueError as error:
        return function, f"Python kernel ({error})"
    return kernel, f"C kernel {entry['symbol']} from {LIBRARY_NAME}"


def _wrapper(python_function, c_function, arguments, output_types: str):
    """A function with ``python_function``'s signature that calls ``c_function`` on ctypes buffers."""
    names = [name for name, _ in arguments]
    sizes = {"step": 0, "constant": 0}
    packs = {"step": [], "constant": []}
    for name, count in arguments:
        array = "constant" if name in CONSTANT_ARGUMENTS else "step"
        sizes[array] += 1 if count is None else count
        packs[array].append(name if count is None else f"*{name}")
    conversions = [f"    result[{i}] = result[{i}] != 0.0" for i, kind in enumerate(output_types) if kind == "b"]
    conversions += [f"    result[{i}] = int(result[{i}])" for i, kind in enumerate(output_types) if kind == "i"]
    constants = [n for n in names if n in CONSTANT_ARGUMENTS]
    # the buffers are globals of the generated function, named apart from any argument
    changed = " or ".join(f"{name} is not _held[{k}]" for k, name in enumerate(constants)) or "False"
    source = "\n".join([
        f"def kernel({', '.join(names)}):",
        f"    if {changed}:",
        f"        _constant_buffer[:] = ({', '.join(packs['constant'])},)" if packs["constant"] else "        pass",
        f"        _held[:] = ({', '.join(constants)},) if all(type(v) is tuple for v in ({', '.join(constants)},)) "
        f"else [None] * {len(constants)}" if constants else "        pass",
        f"    _step_buffer[:] = ({', '.join(packs['step'])},)" if packs["step"] else "    pass",
        "    if _c_function(_step_buffer, _constant_buffer, _out_buffer):",
        f"        return _python_function({', '.join(names)})",
        "    result = _out_buffer[:]",
        *conversions,
        "    return tuple(result)",
    ]) + "\n"
    if any(name.startswith("_") for name in names):
        raise ValueError(f"argument names {names} must not start with '_' (the wrapper's globals)")
    namespace = {
        "_c_function": c_function, "_python_function": python_function,
        "_step_buffer": (ctypes.c_double * max(sizes["step"], 1))(),
        "_constant_buffer": (ctypes.c_double * max(sizes["constant"], 1))(),
        "_out_buffer": (ctypes.c_double * len(output_types))(),
        "_held": [None] * len(constants),
    }
    exec(compile(source, "<gripforce.native_kernel wrapper>", "exec"), namespace)
    kernel = namespace["kernel"]
    kernel.source = python_function.source
    kernel.python_function = python_function
    return kernel
