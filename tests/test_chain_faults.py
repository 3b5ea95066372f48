"""Faults in the chain: a current sensor freezes, drops out (NaN), saturates; the step size changes.

The estimator must flag each through ``status`` while it lasts and recover when the signal does.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosim import runner
from cosim.faults import SensorFault
from cosim.master import CoSimulation
from cosim.scenario import load_scenario
from cosim.system import grip_force_system
from gripforce import status


@pytest.fixture(scope="module")
def faulty_run(built_fmus):
    scenario = load_scenario("paper_static")
    parameters = runner.scenario_parameters(scenario, built_fmus)
    full_scale = 4.0
    parameters.update({"plant.current_noise": 0.002, "estimator.freeze_steps": 20,
                       "estimator.I_max[3]": full_scale})
    faults = [SensorFault("estimator.I[1]", "freeze", 0.2, 0.4),
              SensorFault("estimator.I[2]", "dropout", 0.5, 0.6),
              SensorFault("estimator.I[3]", "saturate", 0.7, 0.8, level=full_scale)]
    simulation = CoSimulation(grip_force_system(), built_fmus, parameters, step_size=0.001, stop_time=1.2,
                              step_changes=[(0.9, 0.002)], faults=faults)
    result = simulation.run()
    return result, simulation


def flagged(result, bit, start, end):
    """Rows whose inputs were sampled in [start, end) (row time = input time + one step)."""
    t = result["time"]
    window = (t > start + 1e-9) & (t <= end + 1e-9)
    return (result["estimator.status"][window] & bit) != 0, (result["estimator.status"][~window] & bit) != 0


def test_frozen_sensor_is_flagged_after_freeze_steps_and_clears(faulty_run):
    result, _ = faulty_run
    inside, _ = flagged(result, status.SENSOR_FROZEN, 0.2 + 0.020, 0.4)
    assert inside.all()
    t = result["time"]
    frozen = (result["estimator.status"] & status.SENSOR_FROZEN) != 0
    # The frozen value equals the reading just before 0.2 s, so its 20th repeat is the row at 0.220 s;
    # the railed value differs from the reading before it, so its 20th repeat is the row at 0.721 s.
    railed = (t >= 0.721 - 1e-9) & (t <= 0.8 + 1e-9)
    expected = ((t >= 0.220 - 1e-9) & (t <= 0.4 + 1e-9)) | railed
    assert np.array_equal(frozen, expected), "a railed reading is constant too, so it also counts as frozen"


def test_dropout_is_refused_held_and_recovers(faulty_run):
    result, simulation = faulty_run
    inside, outside = flagged(result, status.INVALID_INPUT, 0.5, 0.6)
    assert inside.all() and not outside.any()
    assert len([c for _, c in simulation.discards if c == "estimator"]) == 100
    t, w = result["time"], result["estimator.W"]
    held = (t > 0.5 + 1e-9) & (t <= 0.6 + 1e-9)
    assert np.all(w[held] == w[np.flatnonzero(held)[0] - 1])
    assert np.isfinite(w).all()


def test_saturation_is_flagged_while_it_lasts(faulty_run):
    result, _ = faulty_run
    inside, outside = flagged(result, status.CURRENT_SATURATED, 0.7, 0.8)
    assert inside.all() and not outside.any()


def test_step_size_change_is_flagged_once(faulty_run):
    result, _ = faulty_run
    t = result["time"]
    changed = t[(result["estimator.status"] & status.STEP_SIZE_CHANGED) != 0]
    assert changed.tolist() == [pytest.approx(0.902)]
    assert np.diff(t[t >= 0.9]).min() == pytest.approx(0.002)


def test_estimate_is_clean_again_at_the_end(faulty_run):
    result, _ = faulty_run
    assert result["estimator.status"][-1] == status.OK
    assert result["estimator.W"][-1] == pytest.approx(100.0, rel=0.02)
