"""Different FMUs of this project run one after another in one process.

All FMUs of a process share the imported ``gripforce`` and ``gripforce_models`` packages (pythonfmu
puts each FMU's resources on sys.path), and FMPy's simulate_fmu deletes the folder an FMU was
extracted to. A submodule that one FMU imports lazily from a package another FMU imported first
then fails with ModuleNotFoundError (seen: ``gripforce.field_docs`` for GripForceLoad after
GripForceEstimator). The packages therefore import all their modules up front.
"""
from __future__ import annotations

import itertools
import subprocess
import sys
import textwrap
import zipfile

import pytest

SHARED_PACKAGES = ("gripforce", "gripforce_models")

IMPORT_THEN_DELETE = textwrap.dedent("""
    import pathlib, shutil, sys, importlib
    resources = pathlib.Path(sys.argv[1])
    sys.path.insert(0, str(resources))
    import gripforce, gripforce_models, gripforce.fmi_slave
    names = [f"{package}.{module.stem}" for package in sys.argv[2:]
             for module in sorted((resources / package).glob("*.py")) if module.stem != "__init__"]
    shutil.rmtree(resources)
    for name in names:
        importlib.import_module(name)
    print(len(names))
""")

SIMULATE_IN_ORDER = textwrap.dedent("""
    import sys
    from fmpy import simulate_fmu
    for fmu in sys.argv[1:]:
        result = simulate_fmu(fmu, stop_time=0.003, output_interval=0.001)
        assert len(result) == 4, (fmu, len(result))
    print("ok")
""")


def test_shared_packages_need_no_folder_once_imported(tmp_path, built_fmus):
    resources = tmp_path / "resources"
    with zipfile.ZipFile(built_fmus["GripForcePlant"]) as archive:
        members = [m for m in archive.namelist() if m.startswith("resources/")]
        archive.extractall(tmp_path, members)
    modules = [m for m in members if m.endswith(".py") and m.split("/")[1] in SHARED_PACKAGES]
    assert len(modules) > 10
    run = subprocess.run([sys.executable, "-c", IMPORT_THEN_DELETE, str(resources), *SHARED_PACKAGES],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert int(run.stdout) == len([m for m in modules if not m.endswith("__init__.py")])


@pytest.mark.parametrize("order", list(itertools.permutations(["GripForceEstimator", "GripForceLoad",
                                                                 "GripForcePlant"])), ids="-".join)
def test_fmus_simulate_one_after_another_in_one_process(built_fmus, order):
    run = subprocess.run([sys.executable, "-c", SIMULATE_IN_ORDER, *(str(built_fmus[m]) for m in order)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.strip().endswith("ok")
