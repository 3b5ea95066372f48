"""The whole system in a host that is not Python: tests/c_host/system_host.c against the project's master.

Same components, same Gauss-Seidel order, same initialization, same time grid: the results must
be identical; %.17g round-trips a double, so the only allowed difference is none (1e-12 is the
stated bound, for the last row's time label: the master writes stop_time, the host start + n h).
"""

from __future__ import annotations

import numpy as np
import pytest

from c_host.build_host import find_cc
from c_host.system_host import compile_system_host, parse_csv, run_system_host, system_description
from cosim.runner import scenario_parameters
from cosim.system import grip_force_system
from interop_support import detach_from_rest, run_master


@pytest.fixture(scope="module")
def system_host(tmp_path_factory):
    if find_cc() is None:
        pytest.skip("no C compiler `cc` on PATH: cannot build the C system host")
    return compile_system_host(tmp_path_factory.mktemp("system_host"))


@pytest.fixture(scope="module")
def scenario():
    return detach_from_rest()


@pytest.fixture(scope="module")
def described(tmp_path_factory, built_fmus, scenario):
    folder = tmp_path_factory.mktemp("system_description")
    text, columns = system_description(grip_force_system(), built_fmus, scenario_parameters(scenario, built_fmus),
                                       scenario.step_size, scenario.stop_time, folder)
    path = folder / "system.txt"
    path.write_text(text)
    return path, columns


def test_description_lists_the_system(described, built_fmus, scenario):
    path, columns = described
    records = [line.split() for line in path.read_text().splitlines() if line and not line.startswith("#")]
    kinds = [r[0] for r in records]
    system = grip_force_system()
    assert [r[1] for r in records if r[0] == "component"] == [c.name for c in system.components]
    assert kinds.count("connection") == len(system.connections) == 13
    assert kinds.count("parameter") == len(scenario_parameters(scenario, built_fmus))
    assert kinds.count("output") == len(columns) - 1
    assert ["n_steps", "600"] in records


def test_c_host_runs_the_system_like_the_master(system_host, described, built_fmus, scenario):
    path, columns = described
    result = run_system_host(system_host, path, ("--timing",))
    assert result.returncode == 0, result.stderr
    assert "timing: 600 steps" in result.stderr
    host = parse_csv(result.stdout, columns)
    master = run_master(built_fmus, scenario)
    assert host.dtype.names == master.dtype.names and len(host) == len(master) == 601
    for name in master.dtype.names:
        if master[name].dtype == np.float64:
            assert np.max(np.abs(host[name] - master[name])) <= 1e-12, name
        else:
            assert np.array_equal(host[name], master[name]), name
    # Something happened: the pull reached 100 N and the estimate followed it (through the drives' dynamics).
    assert master["load.F_y"].min() == pytest.approx(-100.0, abs=1e-9)
    assert master["estimator.F_y"].min() < -40.0


def test_c_host_rejects_a_broken_description(system_host, described, tmp_path):
    path, _ = described
    broken = tmp_path / "broken.txt"
    broken.write_text(path.read_text().replace("connection 0 ", "connection 0 9999", 1))
    result = run_system_host(system_host, broken)
    assert result.returncode == 1 and "connection source is not a Real output" in result.stderr
