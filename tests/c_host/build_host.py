"""Compile the generic FMI 2.0 Co-Simulation C host ``fmi2_host.c`` with the system ``cc``."""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

HOST_SOURCE = Path(__file__).with_name("fmi2_host.c")


class HostBuildError(RuntimeError):
    """Raised when the C host cannot be compiled."""


def fmi_headers_dir() -> Path:
    """The FMI 2.0 headers shipped with FMPy (``<fmpy package>/c-code``)."""
    import fmpy

    headers = Path(fmpy.__file__).parent / "c-code"
    if not (headers / "fmi2FunctionTypes.h").is_file():
        raise HostBuildError(f"FMI 2.0 headers not found in {headers}")
    return headers


def find_cc() -> str | None:
    """Path of the system C compiler ``cc``, or None."""
    return shutil.which("cc")


def compile_host(out_dir: Path) -> Path:
    """Compile fmi2_host.c into ``out_dir/fmi2_host`` and return the executable's path."""
    cc = find_cc()
    if cc is None:
        raise HostBuildError("no C compiler: `cc` is not on PATH")
    executable = Path(out_dir) / "fmi2_host"
    command = [
        cc, "-std=c99", "-O2", "-Wall", "-Wextra", "-I", str(fmi_headers_dir()),
        str(HOST_SOURCE), "-o", str(executable), "-ldl",
    ]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise HostBuildError(f"{' '.join(command)} failed:\n{result.stderr}")
    return executable


MINIMAL_ENV = {"PATH": "/usr/bin:/bin"}
"""Environment of the C host: no LD_PRELOAD, no LD_LIBRARY_PATH, no PYTHONHOME, no venv on PATH."""


def run_host(host: Path, fmu: Path, arguments: list[str], options: tuple[str, ...] = (), timeout: float = 120):
    """Run the C host on ``fmu`` (extracted next to it) with MINIMAL_ENV; return the CompletedProcess."""
    import fmpy

    description = fmpy.read_model_description(str(fmu))
    unzipped = fmpy.extract(str(fmu), unzipdir=str(Path(fmu).with_suffix("")))
    identifier = description.coSimulation.modelIdentifier
    return subprocess.run(
        [str(host), *options, unzipped, identifier, description.guid, *arguments],
        env=MINIMAL_ENV, capture_output=True, text=True, timeout=timeout,
    )


def csv_rows(stdout: str) -> list[list[float]]:
    """The host's CSV output without its header line, as floats."""
    return [[float(v) for v in line.split(",")] for line in stdout.splitlines()[1:]]
