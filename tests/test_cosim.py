"""End-to-end co-simulation of the system (load -> plant -> estimator) through the project's master."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy.util import read_csv

from cosim import runner
from cosim.__main__ import main as cosim_main
from cosim.master import CoSimulation, write_csv
from cosim.scenario import list_scenarios, load_scenario, parse_assignment
from cosim.system import grip_force_system


def run(name, built_fmus, **overrides):
    scenario = load_scenario(name).with_overrides(overrides)
    return runner.run(scenario, built_fmus)


def test_paper_static_case_meets_the_accuracy_target(built_fmus):
    result, summary = run("paper_static", built_fmus)
    assert abs(summary.steady_state_relative) <= 0.01
    assert summary.band_coverage == 1.0
    assert result["load.W_true"] == pytest.approx(100.0)
    assert result["estimator.W"][-1] == pytest.approx(100.0, rel=1e-3)
    assert np.all(result["estimator.status"] == 0)


def test_mismatched_estimator_is_off_by_the_mismatch_and_still_covered(built_fmus):
    _, summary = run("paper_static_mismatch", built_fmus)
    assert summary.steady_state_relative == pytest.approx(0.10, abs=0.005)
    assert summary.band_coverage == 1.0


def test_time_is_integer_counted_and_rows_match_steps(built_fmus):
    result, _ = run("paper_static", built_fmus, stop_time=0.5)
    assert len(result) == 501
    assert result["time"][-1] == 0.5
    assert np.array_equal(result["time"], np.arange(501) * 0.001)


def test_two_runs_are_bit_identical(built_fmus):
    first, _ = run("detach_pull", built_fmus, stop_time=1.5)
    second, _ = run("detach_pull", built_fmus, stop_time=1.5)
    assert first.tobytes() == second.tobytes()


def test_user_parameter_overrides_the_scenario(built_fmus):
    result, _ = run("paper_static", built_fmus, stop_time=0.1, **{"estimator.mu": 0.6})
    assert result["estimator.F_g_required"][-1] == pytest.approx(100.0 / 0.6, rel=1e-3)
    assert parse_assignment("plant.self_weight=false") == ("plant.self_weight", False)


def test_coupled_signals_reach_the_estimator_unchanged(built_fmus):
    result, _ = run("lift_through_water", built_fmus, stop_time=3.0)
    for i in (1, 2, 3):
        assert np.array_equal(result[f"estimator.tau[{i}]"] != 0.0, result[f"plant.I[{i}]"] != 0.0)
    assert np.array_equal(result["load.F_y"][1:] != 0.0, np.ones(len(result) - 1, bool))


def test_a_step_the_plant_refuses_is_recorded_and_the_plant_holds(built_fmus):
    scenario = load_scenario("paper_static").with_overrides({"stop_time": 0.0105, "step_size": 0.0015})
    simulation = CoSimulation(grip_force_system(), built_fmus, runner.scenario_parameters(scenario, built_fmus),
                              step_size=scenario.step_size, stop_time=scenario.stop_time)
    result = simulation.run()
    assert [name for _, name in simulation.discards] == ["plant"] * 7
    assert np.all(result["plant.q[1]"] == result["plant.q[1]"][0])


def test_cli_run_writes_csv_figure_and_summary(built_fmus, tmp_path, capsys):
    artifacts = tmp_path / "artifacts"
    artifacts.mkdir()
    for model, path in built_fmus.items():
        (artifacts / path.name).write_bytes(path.read_bytes())
    assert cosim_main(["run", "grip_slip", "--artifacts", str(artifacts), "--no-progress"]) == 0
    printed = capsys.readouterr().out
    assert "detection delay" in printed and "RMS error of W" in printed
    csv = read_csv(str(artifacts / "results" / "grip_slip.csv"))
    assert {"load.W_true", "estimator.W", "estimator.W_min", "plant.I[1]", "estimator.grip_secure"} <= set(
        csv.dtype.names)
    assert (artifacts / "results" / "grip_slip.png").stat().st_size > 10_000


def test_list_names_every_scenario(capsys):
    assert cosim_main(["list"]) == 0
    printed = capsys.readouterr().out
    assert set(list_scenarios()) == {"paper_static", "paper_static_mismatch", "detach_pull",
                                     "lift_through_water", "lift_through_water_paper_rule", "grip_slip"}
    for name in list_scenarios():
        assert name in printed


def test_csv_round_trips_through_fmpy(built_fmus, tmp_path):
    result, _ = run("paper_static", built_fmus, stop_time=0.01)
    write_csv(tmp_path / "r.csv", result)
    back = read_csv(str(tmp_path / "r.csv"))
    for name in ("time", "estimator.W", "plant.I[2]"):
        assert np.array_equal(back[name], result[name])


def test_friction_memory_removes_most_of_the_error_after_a_move(built_fmus):
    _, with_memory = run("lift_through_water", built_fmus)
    _, paper_rule = run("lift_through_water_paper_rule", built_fmus)
    assert with_memory.band_coverage == paper_rule.band_coverage == 1.0
    assert abs(with_memory.steady_state_error) < 0.1 * abs(paper_rule.steady_state_error)
    assert with_memory.rms_error < 0.25 * paper_rule.rms_error
