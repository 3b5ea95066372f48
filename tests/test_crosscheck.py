"""FMI cross-check artifacts of the estimator FMU: layout, FMPy's validator, the paper's values."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from fmpy.cross_check import validate_result
from fmpy.cross_check.validate_vendor_repo import read_csv, validate_test_fmu

from cosim import crosscheck, paper_reference as paper

# FMPy's result validator imports scipy.ndimage.filters (deprecated namespace): not ours to fix.
pytestmark = pytest.mark.filterwarnings("ignore:Please import:DeprecationWarning")


@pytest.fixture(scope="module")
def out(tmp_path_factory, estimator_fmu):
    out = tmp_path_factory.mktemp("cross-check")
    crosscheck.generate(estimator_fmu, out)
    return out


@pytest.fixture(scope="module")
def folder(out, estimator_fmu):
    from fmpy import read_model_description

    return crosscheck.model_folder(out, read_model_description(str(estimator_fmu)).version)


def test_layout_passes_fmpys_validator(out, folder):
    assert folder.relative_to(out).parts[:5] == ("fmus", "2.0", "cs", "linux64", "gripforce")
    assert folder.name == "GripForceEstimator"
    assert {p.name for p in folder.iterdir()} == {
        "GripForceEstimator.fmu", "GripForceEstimator_in.csv", "GripForceEstimator_ref.csv",
        "GripForceEstimator_ref.opt", "README.md"}
    fmus, results, problems = crosscheck.validate(out)
    assert (fmus, results, problems) == (1, 1, [])
    opt = dict(line.split(",") for line in (folder / "GripForceEstimator_ref.opt").read_text().split())
    assert float(opt["StepSize"]) == crosscheck.STEP and float(opt["StopTime"]) == crosscheck.STOP


def test_paper_rows_reproduce_the_printed_values(folder):
    reference = read_csv(str(folder / "GripForceEstimator_ref.csv"))
    rows = reference[reference["time"] <= 1.0 + 1e-9]
    assert len(rows) == 101
    printed = paper.PRINTED
    assert np.all(np.abs(rows["F_y"] - (-100.0)) <= printed["F_y"].tolerance)
    assert np.all(np.abs(rows["F_x"]) <= printed["F_x"].tolerance)
    assert np.all(np.abs(rows["W"] - 100.0) <= printed["W"].tolerance)
    assert np.all(np.abs(rows["F_g_required"] - 200.0) <= printed["F_g_min_mu05"].tolerance)
    for i in (1, 2, 3):
        assert np.all(np.abs(rows[f"tau[{i}]"] - printed[f"tau{i}"].value) <= printed[f"tau{i}"].tolerance)
        assert np.all(np.abs(rows[f"tau[{i}]"] / rows["F_y"] - printed[f"J_y{i}"].value) <= printed[f"J_y{i}"].tolerance)
    assert np.all(np.abs(rows["W"] / rows["F_g"] - printed["mu_min"].value) <= printed["mu_min"].tolerance)
    assert not rows["grip_secure"].any()
    secure = reference[(reference["time"] > 1.1 + 1e-9) & (reference["time"] <= 2.0 + 1e-9)]
    assert secure["grip_secure"].all() and np.allclose(secure["F_g"], crosscheck.JAW_FORCE_SECURE)
    second = reference[reference["time"] >= 3.2 + crosscheck.STEP - 1e-9]
    assert np.allclose(second["F_x"], crosscheck.SECOND_FORCE[0], atol=1e-9)
    assert np.allclose(second["F_y"], crosscheck.SECOND_FORCE[1], atol=1e-9)
    checks = crosscheck.reference_checks(reference, crosscheck.default_parameters(folder / "GripForceEstimator.fmu"))
    assert len(checks) == 18 and all(c.passed for c in checks)
    assert "| F_y, Eq. (26) | -100 |" in (folder / "README.md").read_text()


def test_planar_jacobian_is_independent_and_matches_the_paper():
    _, jy = crosscheck.planar_jacobian(paper.Q_RAD, paper.LINK_LENGTHS)
    for i in (1, 2, 3):
        assert jy[i - 1] == pytest.approx(paper.PRINTED[f"J_y{i}"].value, abs=paper.PRINTED[f"J_y{i}"].tolerance)
    jx, jy = crosscheck.planar_jacobian([math.pi / 2, 0.0, 0.0], [1.0, 1.0, 1.0])
    assert jx == pytest.approx([-3.0, -2.0, -1.0]) and jy == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)


def test_an_importer_reproduces_the_reference(folder):
    reference = read_csv(str(folder / "GripForceEstimator_ref.csv"))
    result = crosscheck.simulate(folder / "GripForceEstimator.fmu", crosscheck.read_input_csv(folder))
    assert validate_result(result, reference, 0.0, crosscheck.STOP) is None
    for name in reference.dtype.names:
        assert np.array_equal(result[name].astype(float), reference[name]), name


def test_the_validator_can_fail(folder, tmp_path):
    broken = tmp_path / "fmus" / "2.0" / "cs" / "linux64" / "gripforce" / "0.1.0" / "GripForceEstimator"
    shutil.copytree(folder, broken)
    ref = broken / "GripForceEstimator_ref.csv"
    ref.write_text(ref.read_text().replace("F_y", "F_why", 1))
    (broken / "GripForceEstimator_ref.opt").write_text("StartTime,0.0\nStopTime,4.0\nStepSize,0.01\n")
    problems = validate_test_fmu(str(broken))
    assert any("F_why" in p for p in problems) and any("RelTol" in p for p in problems), problems
