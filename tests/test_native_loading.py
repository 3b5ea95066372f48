"""A patched pythonfmu FMU loads in a plain C host (no LD_PRELOAD) and still works in FMPy.

The C host runs with the environment ``{"PATH": "/usr/bin:/bin"}``: no LD_PRELOAD, no
LD_LIBRARY_PATH, no PYTHONHOME and no directory of the building Python on PATH. libpython is
found through the FMU library's RUNPATH and the stdlib through the Python home pinned by the shim,
even when /usr/bin/python3 is another Python installation.
"""
from __future__ import annotations

import importlib.util
import platform
import shutil
import subprocess
import sys
import sysconfig
import textwrap
import zipfile
from pathlib import Path

import pytest
from numpy.testing import assert_allclose

REPO = Path(__file__).resolve().parents[1]
if str(REPO / "fmu_src") not in sys.path:
    sys.path.insert(0, str(REPO / "fmu_src"))

import fmpy  # noqa: E402
from c_host.build_host import csv_rows, run_host  # noqa: E402
from fmubuild import native_loading  # noqa: E402
from fmubuild.native_loading import (  # noqa: E402
    NativeLoadingError,
    make_loadable_outside_python,
    target_requirements,
)

pytestmark = pytest.mark.skipif(
    sys.platform != "linux" or platform.machine() != "x86_64", reason="linux64 binaries only"
)

VR_X, VR_Y = 0, 1

PROBE_SCRIPT = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class NativeProbeSlave(Fmi2Slave):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.x = 0.0
        self.y = 0.0
        self.register_variable(Real("x", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        import math

        self.y = 2.0 * self.x + math.sin(0.0)
        return self.x >= 0.0
'''


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("native_loading")


@pytest.fixture(scope="module")
def plain_fmu(workdir) -> Path:
    script = workdir / "native_probe_slave.py"
    script.write_text(textwrap.dedent(PROBE_SCRIPT))
    subprocess.run(
        [sys.executable, "-m", "pythonfmu", "build", "-f", str(script), "-d", "plain"],
        check=True, capture_output=True, cwd=workdir,
    )
    return workdir / "plain" / "NativeProbeSlave.fmu"


@pytest.fixture(scope="module")
def patched_fmu(workdir, plain_fmu) -> Path:
    try:
        native_loading.building_libpython()
    except NativeLoadingError as error:
        pytest.skip(str(error))
    patched = workdir / "patched" / plain_fmu.name
    patched.parent.mkdir()
    shutil.copy2(plain_fmu, patched)
    make_loadable_outside_python(patched)
    return patched


def test_unpatched_fmu_fails_to_load_in_c_host(c_host, plain_fmu):
    result = run_host(c_host, plain_fmu, ["0.3", "0.1", f"set:{VR_X}=1.5", f"get:{VR_Y}"])
    assert result.returncode == 1
    assert "undefined symbol: _Py_NoneStruct" in result.stderr


def test_patched_fmu_runs_in_c_host(c_host, patched_fmu):
    result = run_host(c_host, patched_fmu, ["0.3", "0.1", f"set:{VR_X}=1.5", f"get:{VR_Y}"])
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[0] == f"time,i0.vr{VR_Y}"
    assert_allclose(csv_rows(result.stdout), [[0.1, 3.0], [0.2, 3.0], [0.3, 3.0]])


def test_two_instances_in_one_process_are_independent(c_host, patched_fmu):
    sets = [f"set@0:{VR_X}=1", f"set@1:{VR_X}=5"]
    result = run_host(c_host, patched_fmu, ["0.2", "0.1", *sets, f"get:{VR_Y}"], ("--instances", "2"))
    assert result.returncode == 0, result.stderr
    assert_allclose(csv_rows(result.stdout), [[0.1, 2.0, 10.0], [0.2, 2.0, 10.0]])


def test_discarded_step_gives_exit_code_2(c_host, patched_fmu):
    result = run_host(c_host, patched_fmu, ["0.3", "0.1", f"set:{VR_X}=-1", f"get:{VR_Y}"])
    assert result.returncode == 2
    assert "fmi2DoStep returned fmi2Discard" in result.stderr


def simulate_in_fmpy(fmu: Path):
    return fmpy.simulate_fmu(
        str(fmu), stop_time=0.3, output_interval=0.1, start_values={"x": 1.5}, output=["y"]
    )


def test_patched_fmu_still_simulates_in_fmpy(plain_fmu, patched_fmu):
    patched, plain = simulate_in_fmpy(patched_fmu), simulate_in_fmpy(plain_fmu)
    assert patched["y"].tolist() == plain["y"].tolist() == pytest.approx([0.0, 3.0, 3.0, 3.0])


def test_patch_keeps_other_members_and_adds_shim(plain_fmu, patched_fmu):
    library = "binaries/linux64/NativeProbeSlave.so"
    shim = "binaries/linux64/libNativeProbeSlave_pyglobal.so"
    with zipfile.ZipFile(plain_fmu) as plain, zipfile.ZipFile(patched_fmu) as patched:
        assert set(patched.namelist()) == set(plain.namelist()) | {shim}
        for name in plain.namelist():
            if name != library:
                assert patched.read(name) == plain.read(name), name
        assert patched.read(library) != plain.read(library)


def test_patch_is_idempotent(workdir, patched_fmu):
    again = workdir / "again.fmu"
    shutil.copy2(patched_fmu, again)
    make_loadable_outside_python(again)
    with zipfile.ZipFile(again) as archive:
        names = archive.namelist()
        (workdir / "again.so").write_bytes(archive.read("binaries/linux64/NativeProbeSlave.so"))
    needed = native_loading.run_tool(
        [native_loading.find_patchelf(), "--print-needed", str(workdir / "again.so")]
    ).split()
    assert len(names) == len(set(names))
    assert len(needed) == len(set(needed))
    soname = native_loading.building_libpython().soname
    assert {soname, "libNativeProbeSlave_pyglobal.so"} <= set(needed)


def test_missing_compiler_is_reported(workdir, plain_fmu, monkeypatch):
    fmu = workdir / "no_cc.fmu"
    shutil.copy2(plain_fmu, fmu)
    monkeypatch.setattr(native_loading.shutil, "which", lambda name: None)
    with pytest.raises(NativeLoadingError, match="cc"):
        make_loadable_outside_python(fmu)
    assert fmu.read_bytes() == plain_fmu.read_bytes()


def test_static_python_is_reported(workdir, plain_fmu, monkeypatch):
    real = sysconfig.get_config_var
    monkeypatch.setattr(
        native_loading.sysconfig, "get_config_var",
        lambda name: 0 if name == "Py_ENABLE_SHARED" else real(name),
    )
    with pytest.raises(NativeLoadingError, match="--enable-shared"):
        make_loadable_outside_python(plain_fmu)


def test_target_requirements_name_libpython_and_stdlib(patched_fmu):
    text = target_requirements()
    libpython = native_loading.building_libpython()
    assert str(libpython.path) in text
    assert str(libpython.stdlib) in text
