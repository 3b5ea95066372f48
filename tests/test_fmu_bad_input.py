"""Bad input never crashes the host: fmi2Discard, a log message naming the variable, finite held outputs."""

from __future__ import annotations

import math

import pytest
from fmpy.fmi2 import fmi2Discard, fmi2Error

from cosim import paper_reference as paper
from cosim.fmu_io import FmuInstance
from cosim.validate import paper_currents
from gripforce import status

PAPER_POSE = {f"q[{i}]": paper.Q_RAD[i - 1] for i in (1, 2, 3)}


@pytest.fixture
def fmu(estimator_fmu):
    with FmuInstance(estimator_fmu, instance_name="bad_input") as instance:
        yield instance


def paper_inputs(fmu) -> dict:
    currents = paper_currents(fmu.start_values("parameter"))
    return {**PAPER_POSE, **{f"I[{i}]": c for i, c in enumerate(currents, start=1)},
            **{f"qd[{i}]": 0.0 for i in (1, 2, 3)}, "I_jaw": 0.0}


def refused(fmu) -> int:
    """Step once; return the FMI status of the refusal (the step must not succeed)."""
    with pytest.raises(Exception) as error:
        fmu.step(1e-3)
    return error.value.status


def assert_finite(outputs: dict):
    bad = {k: v for k, v in outputs.items() if isinstance(v, float) and not math.isfinite(v)}
    assert bad == {}


@pytest.mark.parametrize("name,value", [("I[2]", float("nan")), ("q[1]", float("inf")), ("qd[3]", float("-inf")),
                                        ("I_jaw", float("nan")), ("I[1]", 1e9), ("qd[2]", 1e4)])
def test_bad_input_is_discarded_logged_and_outputs_hold(fmu, name, value):
    fmu.initialize(paper_inputs(fmu))
    fmu.step(1e-3)
    valid = fmu.outputs()
    fmu.set({name: value})
    assert refused(fmu) in (fmi2Discard, fmi2Error)
    held = fmu.outputs()
    assert held["status"] & status.INVALID_INPUT
    assert {k: v for k, v in held.items() if k != "status"} == {k: v for k, v in valid.items() if k != "status"}
    assert_finite(held)
    messages = [m for _, _, m in fmu.log]
    assert any(name in m and repr(value) in m for m in messages), messages

    fmu.set(paper_inputs(fmu))
    fmu.step(1e-3)
    assert fmu.outputs()["status"] == status.OK


@pytest.mark.parametrize("name,value", [("eta[1]", 1.5), ("mu", 0.0), ("l[2]", -0.1), ("tau_s[3]", 1.0),
                                        ("k_t[2]", float("nan"))])
def test_out_of_range_parameter_is_refused_with_safe_outputs(fmu, name, value):
    fmu.initialize({**paper_inputs(fmu), name: value})
    assert refused(fmu) in (fmi2Discard, fmi2Error)
    out = fmu.outputs()
    assert out["status"] & status.INVALID_PARAMETER
    assert out["W"] == 0.0 and out["grip_secure"] is False
    assert_finite(out)
    assert any(name in m for _, _, m in fmu.log), fmu.log


def test_tunable_parameter_fixed_mid_run_recovers(fmu):
    fmu.initialize(paper_inputs(fmu))
    fmu.step(1e-3)
    fmu.set({"mu": -1.0})
    refused(fmu)
    fmu.set({"mu": 0.6})
    fmu.step(1e-3)
    out = fmu.outputs()
    assert out["status"] == status.OK
    assert out["F_g_required"] == pytest.approx(100.0 / 0.6, rel=1e-3)


def test_singular_pose_gives_a_damped_finite_estimate(fmu):
    fmu.initialize({"q[1]": 0.0, "q[2]": 0.0, "q[3]": 0.0, "I[1]": 1.0, "I[2]": 0.5, "I[3]": 0.3})
    fmu.step(1e-3)
    out = fmu.outputs()
    assert out["status"] & status.NEAR_SINGULAR
    assert out["sigma_min"] == pytest.approx(0.0, abs=1e-12)
    assert_finite(out)


def test_saturated_current_is_flagged_but_estimated(fmu):
    inputs = paper_inputs(fmu)
    inputs["I[1]"] = fmu.start_values("parameter")["I_max[1]"]
    fmu.initialize(inputs)
    fmu.step(1e-3)
    out = fmu.outputs()
    assert out["status"] == status.CURRENT_SATURATED
    assert out["W"] > 0.0
