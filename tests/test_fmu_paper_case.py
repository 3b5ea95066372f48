"""The paper's reference table (Eqs. 17-31) through the built FMU, via the validation command."""

from __future__ import annotations

import pytest

from cosim import paper_reference as paper
from cosim import validate
from cosim.fmu_io import FmuInstance
from gripforce.kinematics import PlanarSerialArm


def test_every_printed_paper_value_is_matched(estimator_fmu):
    checks = validate.paper_checks(estimator_fmu)
    assert {c.key for c in checks} == set(paper.PRINTED)
    failed = [(c.printed.equation, c.printed.quantity, c.fmu_value) for c in checks if not c.passed]
    assert failed == []


def test_validation_command_exits_zero_and_prints_the_table(estimator_fmu, capsys):
    assert validate.main(["--fmu", str(estimator_fmu)]) == 0
    printed = capsys.readouterr().out
    assert "(30)" in printed and "(22)" in printed and "15 of 15 paper values matched" in printed


def test_exact_jacobian_torques_give_exactly_the_paper_force(estimator_fmu):
    """Sign convention: f = [0, -100] N maps to tau = J^T f, and the FMU inverts it."""
    tau = [-100.0 * j for j in PlanarSerialArm(paper.LINK_LENGTHS).jacobian(paper.Q_RAD)[1]]
    with FmuInstance(estimator_fmu) as fmu:
        p = fmu.start_values("parameter")
        currents = {f"I[{i}]": tau[i - 1] / (p[f"eta[{i}]"] * p[f"r[{i}]"] * p[f"k_t[{i}]"]) for i in (1, 2, 3)}
        fmu.initialize({**{f"q[{i}]": paper.Q_RAD[i - 1] for i in (1, 2, 3)}, **currents})
        fmu.step(1e-3)
        out = fmu.outputs()
    assert out["F_x"] == pytest.approx(0.0, abs=1e-9)
    assert out["F_y"] == pytest.approx(-100.0, rel=1e-12)
    assert out["W"] == pytest.approx(100.0, rel=1e-12)
    assert out["status"] == 0
    assert out["W_min"] < 100.0 < out["W_max"]
    assert out["F_n_sum"] == pytest.approx(0.0, abs=1e-9)
