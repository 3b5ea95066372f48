"""Make a pythonfmu FMU loadable by hosts that are not Python processes (Linux x86_64).

pythonfmu's ``binaries/linux64/<id>.so`` does not link libpython: a C/C++ host that dlopens it
fails with ``undefined symbol: _Py_NoneStruct``. :func:`make_loadable_outside_python` adds, as
NEEDED entries of that library, the building Python's libpython and a tiny shim library whose
constructor promotes libpython to global symbol scope (stdlib extension modules such as ``math``
need that) and pins the Python home to the building installation (unless PYTHONHOME is set, so a
foreign ``python3`` on PATH cannot redirect the stdlib search), and sets the RUNPATH to
``$ORIGIN:<LIBDIR of the building Python>``. The same rewrite removes pythonfmu's exit-time
use-after-free (:mod:`fmubuild.exit_finalizer`), which crashes Python and C hosts alike.
"""
from __future__ import annotations

import copy
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path

from .exit_finalizer import disarm_exit_finalizer

SHIM_SOURCE = Path(__file__).with_name("pyglobal_shim.c")
BINARY_DIR = "binaries/linux64"


class NativeLoadingError(RuntimeError):
    """Raised when an FMU cannot be made loadable outside a Python process."""


@dataclass(frozen=True)
class LibPython:
    """The shared libpython of the running (building) interpreter."""

    soname: str
    libdir: Path
    prefix: Path
    exec_prefix: Path

    @property
    def path(self) -> Path:
        """Absolute path of the shared library."""
        return self.libdir / self.soname

    @property
    def home(self) -> str:
        """The PYTHONHOME value of the installation: ``prefix`` or ``prefix:exec_prefix``."""
        if self.prefix == self.exec_prefix:
            return str(self.prefix)
        return f"{self.prefix}:{self.exec_prefix}"

    @property
    def stdlib(self) -> Path:
        """Directory of the interpreter's standard library."""
        return Path(sysconfig.get_path("stdlib"))


def building_libpython() -> LibPython:
    """Describe the shared libpython of this interpreter; raise if it is statically linked."""
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        raise NativeLoadingError(
            f"{sys.executable} is not built with --enable-shared: there is no libpython to link "
            "the FMU against. Build the FMU with a shared-library CPython "
            "(e.g. pyenv with PYTHON_CONFIGURE_OPTS=--enable-shared)."
        )
    soname = sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY")
    libpython = LibPython(
        soname=soname,
        libdir=Path(sysconfig.get_config_var("LIBDIR")),
        prefix=Path(sys.base_prefix),
        exec_prefix=Path(sys.base_exec_prefix),
    )
    if not libpython.path.is_file():
        raise NativeLoadingError(f"{libpython.path} is missing although Py_ENABLE_SHARED is set")
    return libpython


def find_cc() -> str:
    """Path of the system C compiler ``cc``."""
    cc = shutil.which("cc")
    if cc is None:
        raise NativeLoadingError("no C compiler: `cc` is not on PATH (install gcc or clang)")
    return cc


def find_patchelf() -> str:
    """Path of ``patchelf``: on PATH, else the one the ``patchelf`` wheel put beside Python."""
    on_path = shutil.which("patchelf")
    if on_path:
        return on_path
    for scripts in (sysconfig.get_path("scripts"), Path(sys.prefix) / "bin"):
        candidate = Path(scripts) / "patchelf"
        if candidate.is_file():
            return str(candidate)
    raise NativeLoadingError(
        "patchelf not found on PATH nor in this Python's bin directory: `pip install patchelf`"
    )


def run_tool(args: list[str]) -> str:
    """Run a build tool, return its stdout, raise NativeLoadingError with its stderr on failure."""
    result = subprocess.run(args, capture_output=True, text=True)
    if result.returncode != 0:
        raise NativeLoadingError(f"{' '.join(args)} failed ({result.returncode}): {result.stderr}")
    return result.stdout


def model_identifier(archive: zipfile.ZipFile) -> str:
    """The Co-Simulation modelIdentifier from the archive's modelDescription.xml."""
    root = ET.fromstring(archive.read("modelDescription.xml"))
    cosimulation = root.find("CoSimulation")
    if cosimulation is None:
        raise NativeLoadingError("modelDescription.xml has no <CoSimulation> element")
    return cosimulation.attrib["modelIdentifier"]


def shim_name(identifier: str) -> str:
    """File name of the shim library for an FMU."""
    return f"lib{identifier}_pyglobal.so"


def c_string_literal(text: str) -> str:
    """``text`` as a C string literal."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def compile_shim(cc: str, libpython: LibPython, output: Path) -> None:
    """Compile pyglobal_shim.c: promotes ``libpython`` to RTLD_GLOBAL and pins its Python home."""
    run_tool([
        cc, "-shared", "-fPIC", "-O2",
        f"-DPYGLOBAL_LIBPYTHON={c_string_literal(libpython.soname)}",
        f"-DPYGLOBAL_HOME=L{c_string_literal(libpython.home)}",
        str(SHIM_SOURCE), "-o", str(output), "-ldl",
    ])


def patch_library(patchelf: str, library: Path, needed: list[str], rpath: str) -> None:
    """Add the missing NEEDED entries to ``library`` and set its RUNPATH."""
    present = run_tool([patchelf, "--print-needed", str(library)]).split()
    args = [patchelf]
    for name in needed:
        if name not in present:
            args += ["--add-needed", name]
    run_tool(args + ["--set-rpath", rpath, str(library)])


def rewrite_archive(fmu_path: Path, replaced: dict[str, bytes], added: dict[str, bytes]) -> None:
    """Rewrite the zip in place: replace and add members, copy all others unchanged."""
    temporary = fmu_path.with_name(fmu_path.name + ".tmp")
    with zipfile.ZipFile(fmu_path) as source, zipfile.ZipFile(temporary, "w") as target:
        target.comment = source.comment
        for info in source.infolist():
            if info.filename in added:
                continue
            data = replaced.get(info.filename)
            target.writestr(copy.copy(info), source.read(info) if data is None else data)
        template = source.getinfo(next(iter(replaced)))
        for name, data in added.items():
            target.writestr(new_member_info(name, template), data)
    temporary.replace(fmu_path)


def new_member_info(name: str, template: zipfile.ZipInfo) -> zipfile.ZipInfo:
    """A ZipInfo for an added executable member, dated like ``template``."""
    info = zipfile.ZipInfo(name, date_time=template.date_time)
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = 0o100755 << 16
    return info


def make_loadable_outside_python(fmu_path: Path) -> None:
    """Patch a built pythonfmu FMU in place so that non-Python hosts can dlopen its linux64 binary.

    Adds ``binaries/linux64/lib<id>_pyglobal.so`` and rewrites ``binaries/linux64/<id>.so``
    (NEEDED libpython and the shim, RUNPATH ``$ORIGIN:<LIBDIR>``, no exit-time finalizer); every
    other member is copied unchanged. Idempotent. The FMU keeps working in Python hosts such as FMPy.
    """
    fmu_path = Path(fmu_path)
    libpython = building_libpython()
    cc, patchelf = find_cc(), find_patchelf()
    with zipfile.ZipFile(fmu_path) as archive:
        identifier = model_identifier(archive)
        library_member = f"{BINARY_DIR}/{identifier}.so"
        library_bytes = archive.read(library_member)
    shim_member = f"{BINARY_DIR}/{shim_name(identifier)}"
    with tempfile.TemporaryDirectory() as work:
        library, shim = Path(work) / f"{identifier}.so", Path(work) / shim_name(identifier)
        library.write_bytes(library_bytes)
        disarm_exit_finalizer(library)
        compile_shim(cc, libpython, shim)
        rpath = f"$ORIGIN:{libpython.libdir}"
        patch_library(patchelf, library, [libpython.soname, shim.name], rpath)
        rewrite_archive(
            fmu_path, {library_member: library.read_bytes()}, {shim_member: shim.read_bytes()}
        )


def target_requirements() -> str:
    """What a machine needs to run a patched FMU from a non-Python host, as human-readable text."""
    libpython = building_libpython()
    return (
        f"Linux x86_64, glibc at least that of the build machine, and CPython "
        f"{sys.version.split()[0]} (built with --enable-shared) installed at {libpython.home}:\n"
        f"- {libpython.path}, found through the FMU library's RUNPATH "
        "(LD_LIBRARY_PATH may point to another copy of the same version);\n"
        f"- its standard library {libpython.stdlib}: the shim pins the Python home to "
        f"{libpython.home} unless PYTHONHOME is set, so PATH does not matter "
        "(except that a venv's python3 first on PATH adds that venv's site-packages).\n"
        "Nothing else if the FMU scripts import only the standard library: pythonfmu itself "
        "ships in the FMU's resources. Third-party imports must be installed in that Python."
    )
