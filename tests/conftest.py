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
