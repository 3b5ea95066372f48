"""pythonfmu's exit-time use-after-free is gone from the built FMUs.

pythonfmu 0.7.0's library resets a static shared_ptr from an ELF destructor that runs after the
static destructors at process exit (fmubuild/exit_finalizer.py). In CI this killed a finished
FMPy run with ``free(): corrupted unsorted chunks``; whether it crashes depends on the heap, so
these tests look at it with valgrind, which sees the invalid read every time.
"""
from __future__ import annotations

import platform
import shutil
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest

import pythonfmu
from fmubuild.exit_finalizer import (
    ENDBR64,
    RET,
    ExitFinalizerError,
    disarm_exit_finalizer,
    finalizer_file_offset,
)

pytestmark = pytest.mark.skipif(
    sys.platform != "linux" or platform.machine() != "x86_64", reason="linux64 binaries only"
)

PRISTINE_LIBRARY = Path(pythonfmu.__file__).parent / "resources/binaries/linux64/libpythonfmu-export.so"

SIMULATE_EACH = textwrap.dedent("""
    import sys
    from fmpy import simulate_fmu
    for fmu in sys.argv[1:]:
        assert len(simulate_fmu(fmu, stop_time=0.003, output_interval=0.001)) == 4
""")

# ld.so compares the RUNPATH's "$ORIGIN" word-wise and reads past the 8-byte string it strdup'ed:
# harmless, and not ours.
LD_SO_SUPPRESSION = textwrap.dedent("""
    {
       ld.so word-wise strncmp of a short RUNPATH entry
       Memcheck:Addr8
       fun:strncmp
       fun:is_dst
    }
""")

VALGRIND_ERROR_EXIT = 97


def run_under_valgrind(tmp_path: Path, fmus: list[Path]) -> subprocess.CompletedProcess:
    if shutil.which("valgrind") is None:
        pytest.skip("valgrind is not installed")
    suppressions = tmp_path / "ld_so.supp"
    suppressions.write_text(LD_SO_SUPPRESSION)
    return subprocess.run(
        ["valgrind", f"--error-exitcode={VALGRIND_ERROR_EXIT}", f"--suppressions={suppressions}",
         sys.executable, "-c", SIMULATE_EACH, *map(str, fmus)],
        capture_output=True, text=True, timeout=600,
    )


def with_pristine_library(fmu: Path, destination: Path) -> Path:
    """A copy of ``fmu`` whose linux64 library is pythonfmu's, unrepaired (FMPy can still load it)."""
    member = f"binaries/linux64/{fmu.stem}.so"
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(destination, "w", zipfile.ZIP_DEFLATED) as target:
        for info in source.infolist():
            data = PRISTINE_LIBRARY.read_bytes() if info.filename == member else source.read(info)
            target.writestr(info, data)
    return destination


def test_unrepaired_library_reads_freed_memory_at_exit(tmp_path, estimator_fmu):
    unrepaired = with_pristine_library(estimator_fmu, tmp_path / estimator_fmu.name)
    run = run_under_valgrind(tmp_path, [unrepaired])
    assert run.returncode == VALGRIND_ERROR_EXIT, run.stderr[-3000:]
    assert "Invalid read" in run.stderr
    assert "by 0x" in run.stderr and "finalizePythonInterpreter" in run.stderr


def test_built_fmus_exit_clean_under_valgrind(tmp_path, built_fmus):
    run = run_under_valgrind(tmp_path, list(built_fmus.values()))
    assert run.returncode == 0, run.stderr[-3000:]
    assert "ERROR SUMMARY: 0 errors" in run.stderr


def test_every_built_library_returns_at_once_from_the_finalizer(tmp_path, built_fmus):
    for identifier, fmu in built_fmus.items():
        library = tmp_path / f"{identifier}.so"
        with zipfile.ZipFile(fmu) as archive:
            library.write_bytes(archive.read(f"binaries/linux64/{identifier}.so"))
        offset = finalizer_file_offset(library)
        assert library.read_bytes()[offset:offset + 5] == ENDBR64 + RET, identifier


def test_disarming_changes_one_byte_and_is_idempotent(tmp_path):
    library = tmp_path / "lib.so"
    shutil.copy2(PRISTINE_LIBRARY, library)
    before = library.read_bytes()
    assert disarm_exit_finalizer(library) is True
    after = library.read_bytes()
    changed = [i for i, (a, b) in enumerate(zip(before, after)) if a != b]
    assert len(before) == len(after) and changed == [finalizer_file_offset(library) + len(ENDBR64)]
    assert disarm_exit_finalizer(library) is False
    assert library.read_bytes() == after


def test_unknown_prologue_is_refused_untouched(tmp_path):
    library = tmp_path / "lib.so"
    code = bytearray(PRISTINE_LIBRARY.read_bytes())
    offset = finalizer_file_offset(PRISTINE_LIBRARY)
    code[offset:offset + 5] = b"\x90" * 5
    library.write_bytes(bytes(code))
    with pytest.raises(ExitFinalizerError, match="prologue"):
        disarm_exit_finalizer(library)
    assert library.read_bytes() == bytes(code)


def test_library_without_the_symbol_is_refused(tmp_path):
    with pytest.raises(ExitFinalizerError, match="exports no finalizePythonInterpreter"):
        disarm_exit_finalizer(Path(sys.executable).resolve())
