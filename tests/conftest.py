"""Shared fixtures: the FMUs are built once per test session from the working tree."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
for path in (REPO / "fmu_src", REPO):
    if str(path) not in sys.path:
        sys.path.insert(0, str(path))


@pytest.fixture(scope="session")
def built_fmus(tmp_path_factory) -> dict[str, Path]:
    """Every FMU of build_fmu.py, freshly built into a temporary folder, by model identifier."""
    from fmubuild.builder import build
    from fmubuild.specs import fmu_specs

    dest = tmp_path_factory.mktemp("fmus")
    return {identifier: build(spec, dest) for identifier, spec in fmu_specs().items()}


@pytest.fixture(scope="session")
def estimator_fmu(built_fmus) -> Path:
    return built_fmus["GripForceEstimator"]


@pytest.fixture(scope="session")
def c_host(tmp_path_factory) -> Path:
    """The plain C FMI 2.0 host of tests/c_host, compiled with the system compiler."""
    from c_host.build_host import compile_host, find_cc

    if find_cc() is None:
        pytest.skip("no C compiler `cc` on PATH: cannot build the C FMI host")
    return compile_host(tmp_path_factory.mktemp("c_host"))
