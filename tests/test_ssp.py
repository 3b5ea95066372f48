"""The system as an SSP archive: its structure, and FMPy's simulate_ssp against the project's master.

FMPy runs the connections Jacobi-style (all FMUs step, then every connection is applied), starts
every connector at 0.0 and accumulates time as a float. On a scenario that starts at rest with
F(0) = 0, its result must be *exactly* the master's result delayed by one step per connection
when the master runs on FMPy's time points, and differ from the master on its own time grid by
no more than the load's slope times the time rounding.
"""

from __future__ import annotations

import zipfile

import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd, read_ssv
from lxml import etree

from cosim import ssp
from cosim.runner import scenario_parameters
from cosim.scenario import load_scenario
from cosim.system import grip_force_system
from interop_support import detach_from_rest, fmpy_points, max_slope, run_master, ulp


@pytest.fixture(scope="module")
def scenario():
    return detach_from_rest()


@pytest.fixture(scope="module")
def archive(tmp_path_factory, built_fmus, scenario):
    return ssp.export_ssp(scenario, built_fmus, tmp_path_factory.mktemp("ssp") / f"{scenario.name}.ssp")


@pytest.fixture(scope="module")
def fmpy_result(archive):
    return ssp.run_fmpy(archive)


@pytest.fixture(scope="module")
def master(built_fmus, scenario):
    return run_master(built_fmus, scenario)


def test_archive_layout_and_ssd(archive, built_fmus, scenario):
    system = grip_force_system()
    with zipfile.ZipFile(archive) as z:
        names = set(z.namelist())
        raw = z.read(ssp.SSD_NAME)
    assert names == {"SystemStructure.ssd", f"resources/{scenario.name}.ssv",
                     *(f"resources/{m}.fmu" for m in built_fmus)}
    ssd = read_ssd(str(archive))  # validates against FMPy's SSP 1.0 schema
    assert ssd.version == "1.0"
    components = {c.name: c for c in ssd.system.elements}
    assert [c.name for c in ssd.system.elements] == [c.name for c in system.components]
    assert {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections} == \
        {(*c.source.split(".", 1), *c.target.split(".", 1)) for c in system.connections}
    # Only connected inputs are declared (FMPy), every output is (so FMPy's result has them all).
    targets = {c.target for c in system.connections}
    for name, component in components.items():
        for connector in component.connectors:
            assert connector.kind == "output" or f"{name}.{connector.name}" in targets
    assert {c.name for c in components["estimator"].connectors if c.kind == "output"} >= {"F_y", "W", "status"}
    # What libcosim's parser needs, literally.
    root = etree.fromstring(raw)
    for prefix in ("ssd", "ssc", "ssv", "osp"):
        assert f"<{prefix}:".encode() in raw, prefix
    for connection in root.iter(f"{{{ssp.NS['ssd']}}}Connection"):
        assert connection.get("startElement") and connection.get("endElement")
    for connector in root.iter(f"{{{ssp.NS['ssd']}}}Connector"):
        assert len(connector) == 1 and etree.QName(connector[0]).namespace == ssp.NS["ssc"]
    algorithm = root.find("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm",
                          ssp.NS)
    assert algorithm.get("baseStepSize") == "0.001" and algorithm.get("numWorkerThreads") == "0"
    assert ssp.default_experiment(archive) == (0.0, scenario.stop_time, scenario.step_size)


def test_parameter_set_holds_the_scenario_values(archive, built_fmus, scenario):
    expected = scenario_parameters(scenario, built_fmus)
    parameter_set = read_ssv(str(archive), resource=ssp.ssv_resource(archive))  # validates the .ssv
    values = {p.name: (p.type, p.value) for p in parameter_set.parameters}
    assert set(values) == set(expected)
    for name, value in expected.items():
        kind, text = values[name]
        if kind == "Real":
            assert float(text) == value  # repr: exact round trip
        elif kind == "Integer":
            assert int(text) == value
        else:
            assert text == ("true" if value else "false")
    # The same values, with bare names, bound to each component (what libcosim applies).
    ssd = read_ssd(str(archive))
    inline = {f"{c.name}.{p.name}": p.value for c in ssd.system.elements for b in c.parameterBindings
              for s in b.parameterValues for p in s.parameters}
    assert inline == {name: text for name, (_, text) in values.items()}


def test_fmpy_booleans_need_the_repaired_parameter_set(tmp_path, built_fmus):
    """read_ssv keeps 'false' as a string and simulate_ssp sets it as True: plant.self_weight = false is lost."""
    from fmpy.ssp.simulation import simulate_ssp

    scenario = load_scenario("paper_static").with_overrides({"stop_time": 0.003})
    assert scenario_parameters(scenario, built_fmus)["plant.self_weight"] is False
    archive = ssp.export_ssp(scenario, built_fmus, tmp_path / "paper_static.ssp")
    raw = simulate_ssp(str(archive), stop_time=0.003, step_size=0.001,
                       parameter_set=read_ssv(str(archive), resource=ssp.ssv_resource(archive)))
    repaired = ssp.run_fmpy(archive)
    master = run_master(built_fmus, scenario)
    # No self weight and F = 0 in FMPy's first step (zero connectors): the load torque is J^T 0 = 0.
    assert repaired["plant.tau_load[1]"][0] == pytest.approx(0.0, abs=1e-9)
    assert abs(raw["plant.tau_load[1]"][0]) > 1.0  # the links' weight came back
    # Then J^T F with the paper's F; q has barely moved (FMPy's plant started at rest with F = 0).
    assert repaired["plant.tau_load[2]"][-1] == pytest.approx(master["plant.tau_load[2]"][-1], abs=1e-3)
    assert abs(raw["plant.tau_load[2]"][-1] - master["plant.tau_load[2]"][-1]) > 1.0


def test_fmpy_is_the_master_delayed_one_step_per_connection(fmpy_result, built_fmus, scenario):
    h = scenario.step_size
    n = len(fmpy_result)
    # FMPy labels row j with the start of its step, accumulated as a float; it holds the values after the step.
    assert fmpy_result["time"][1] == h and n in (600, 601)
    assert np.max(np.abs(fmpy_result["time"] - np.arange(n) * h)) < 1e-12
    on_fmpy_grid = run_master(built_fmus, scenario, fmpy_points(n, h))
    aligned = ssp.jacobi_alignment(fmpy_result, on_fmpy_grid)
    assert len(aligned) == 48
    for column, (tool, expected) in aligned.items():
        assert np.array_equal(tool, expected), column  # bit for bit: nothing else differs
    assert ssp.jacobi_depths(grip_force_system()) == {"load": 0, "plant": 1, "estimator": 2}


def test_fmpy_float_time_is_bounded_by_the_load_slope(fmpy_result, master, scenario):
    """On the master's own grid only the load's evaluation time differs: |dF| <= max|dF/dt| * |dt| + rounding."""
    h = scenario.step_size
    n = len(fmpy_result)
    fmpy_time = np.array([t for t, _ in fmpy_points(n, h)])
    # The load evaluates F at the end of each step: FMPy's t_j + h against the master's j h + h.
    dt = np.max(np.abs((fmpy_time + h) - (np.arange(n) * h + h)))
    assert 0.0 < dt < 1e-14
    aligned = ssp.jacobi_alignment(fmpy_result, master)
    for column in ("load.F_y", "load.W_true"):
        tool, expected = aligned[column]
        bound = max_slope(master[column], h) * dt + 8 * ulp(np.max(np.abs(expected)))
        assert np.max(np.abs(tool - expected)) <= bound, column
    # Downstream the same rounding, filtered by the plant: far below anything physical.
    for column in ("plant.I[1]", "estimator.F_y", "estimator.W"):
        tool, expected = aligned[column]
        assert np.max(np.abs(tool - expected)) < 1e-9 * (1.0 + np.max(np.abs(expected))), column


def test_unaligned_difference_is_what_the_delays_produce(fmpy_result, master, scenario):
    """Compared at the same physical time, FMPy lags by d steps: bounded by the master's own change over d steps."""
    n = len(fmpy_result)
    k = np.arange(n) + 1                     # FMPy row j is at t_{j+1}
    for column, depth in (("plant.I[2]", 1), ("estimator.F_y", 2), ("estimator.W", 2)):
        ok = (k - depth >= 1) & (k < len(master))
        tool, now = fmpy_result[column][ok], master[column][k[ok]]
        envelope = np.max(np.abs([master[column][k[ok] - i] - now for i in range(depth + 1)]), axis=0)
        difference = np.abs(tool - now)
        assert np.all(difference <= envelope + 1e-9), column
    # The release (100 N in 20 ms) makes the 2-step lag of the estimate visible.
    tool, now = fmpy_result["estimator.F_y"][1:n - 1], master["estimator.F_y"][2:n]
    assert np.max(np.abs(tool - now)) > 5.0


def test_cli_export_and_run(tmp_path, built_fmus):
    artifacts = next(iter(built_fmus.values())).parent
    out = tmp_path / "paper_static.ssp"
    assert ssp.main(["export", "paper_static", "-o", str(out), "--stop-time", "0.005",
                     "--artifacts", str(artifacts)]) == 0
    assert ssp.default_experiment(out)[1] == 0.005
    assert ssp.main(["run", str(out), "--tool", "fmpy", "-o", str(tmp_path / "fmpy.csv")]) == 0
    lines = (tmp_path / "fmpy.csv").read_text().splitlines()
    assert lines[0].startswith('"time","load.F_x"') and len(lines) in (6, 7)
