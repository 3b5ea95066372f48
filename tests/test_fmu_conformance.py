"""The built estimator FMU's model description: validation, units, ranges, variability, docs."""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmubuild.documentation import readme_block
from gripforce.estimator_variables import estimator_variables

REPO = Path(__file__).resolve().parents[1]


def test_validate_fmu_reports_nothing(built_fmus):
    for identifier, fmu in built_fmus.items():
        assert validate_fmu(str(fmu)) == [], identifier


def test_interface_contract_names_and_identifier(estimator_fmu):
    md = read_model_description(str(estimator_fmu))
    assert md.coSimulation.modelIdentifier == "GripForceEstimator"
    by_name = {v.name: v for v in md.modelVariables}
    expected_inputs = [f"{b}[{i}]" for b in ("q", "qd", "I") for i in (1, 2, 3)] + ["I_jaw"]
    assert [v.name for v in md.modelVariables if v.causality == "input"] == expected_inputs
    for name in ["tau[1]", "tau_eff[3]", "F_x", "F_y", "M_z", "W", "W_min", "W_max", "F_g_required", "F_g",
                 "F_n1", "F_n2", "slip_margin", "grip_secure", "manipulability", "status"]:
        assert by_name[name].causality == "output", name
    assert by_name["grip_secure"].type == "Boolean" and by_name["status"].type == "Integer"
    assert [float(by_name[f"l[{i}]"].start) for i in (1, 2, 3)] == [0.20, 0.18, 0.156]
    assert float(by_name["mu"].start) == 0.5 and float(by_name["safety_factor"].start) == 1.0


def test_every_variable_has_a_description_and_reals_have_defined_units(estimator_fmu):
    md = read_model_description(str(estimator_fmu))
    defined = {u.name for u in md.unitDefinitions}
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit in defined, v.name
    by_name = {v.name: v for v in md.modelVariables}
    assert by_name["F_x"].unit == "N" and by_name["tau[1]"].unit == "N.m" and by_name["q[2]"].unit == "rad"


def test_physical_parameters_carry_ranges_and_variability(estimator_fmu):
    md = read_model_description(str(estimator_fmu))
    by_name = {v.name: v for v in md.modelVariables}
    for i in (1, 2, 3):
        eta = by_name[f"eta[{i}]"]
        assert 0.0 < float(eta.min) and float(eta.max) == 1.0
        assert float(by_name[f"l[{i}]"].min) > 0.0
    assert float(by_name["mu"].min) > 0.0
    assert by_name["mu"].variability == "tunable" and by_name["k_t[1]"].variability == "fixed"
    assert all(v.variability in ("fixed", "tunable") for v in md.modelVariables if v.causality == "parameter")
    assert by_name["status"].variability == "discrete"
    assert float(md.defaultExperiment.stepSize) == pytest.approx(1e-3)


def test_fmu_ships_documentation_and_target_requirements(estimator_fmu):
    with zipfile.ZipFile(estimator_fmu) as archive:
        names = archive.namelist()
        page = archive.read("documentation/index.html").decode()
        note = archive.read("resources/REQUIREMENTS.txt").decode()
    assert "binaries/linux64/GripForceEstimator.so" in names
    for v in estimator_variables():
        assert v.name in page
    assert "Sign convention" in page and "internal force" in page
    assert "libpython" in note


def test_readme_variable_table_is_generated_from_the_table():
    readme = (REPO / "README.md").read_text()
    assert readme_block(estimator_variables()) in readme, (
        "README variable table is stale: run `python -m fmubuild.documentation`")
