"""Shared pieces of the interoperability tests (SSP/FMPy, OSP/libcosim, C host)."""

from __future__ import annotations

import numpy as np

from cosim.master import CoSimulation
from cosim.runner import scenario_parameters
from cosim.scenario import load_scenario
from cosim.system import grip_force_system

STOP_TIME = 0.6
"""Short runs: 600 steps of 1 ms."""


def detach_from_rest(stop_time: float = STOP_TIME):
    """detach_pull starting from F = 0: no sample weight, pull from 0.1 s to 100 N at 0.4 s, released in 20 ms.

    F(0) = 0 makes every tool's initial plant equilibrium the same (FMPy's connectors start at
    0.0; libcosim and FMPy initialise the plant before the load FMU has computed F(0)), so a
    Jacobi tool's result is *exactly* the master's delayed by one step per connection. The
    release (5 N per step) makes a one-step delay visible.
    """
    return load_scenario("detach_pull").with_overrides({
        "stop_time": stop_time, "load.detach_pull.sample_net_weight": 0.0,
        "load.detach_pull.t_start": 0.1, "load.detach_pull.t_free": 0.4})


def run_master(fmus: dict, scenario, points=None) -> np.ndarray:
    """The project's master on the scenario; ``points`` [(t_k, h_k)] replaces its time grid.

    With ``points`` the master runs on another tool's communication points (FMPy's
    float-accumulated times, libcosim's nanosecond times), so that comparing with that tool
    isolates the ordering from the time rounding.
    """
    system = grip_force_system()
    simulation = CoSimulation(system, fmus, scenario_parameters(scenario, fmus), step_size=scenario.step_size,
                              stop_time=scenario.stop_time)
    if points is not None:
        if not hasattr(simulation, "points"):
            raise RuntimeError("cosim.master.CoSimulation has no `points` schedule to replace")
        simulation.points = [(t, h, t + h) for t, h in points]
        simulation.n_steps = len(points)
    return simulation.run()


def fmpy_points(n_steps: int, h: float) -> list[tuple[float, float]]:
    """simulate_ssp's communication points: time += step_size, from 0.0."""
    points, t = [], 0.0
    for _ in range(n_steps):
        points.append((t, h))
        t += h
    return points


def libcosim_points(n_steps: int, h: float) -> list[tuple[float, float]]:
    """libcosim's: integer nanoseconds converted as ns / 1e9; step = t_k+1 - t_k (jitters by an ulp)."""
    step_ns = int(round(h * 1e9))
    times = [(k * step_ns) / 1e9 for k in range(n_steps + 1)]
    return [(times[k], times[k + 1] - times[k]) for k in range(n_steps)]


def max_slope(values: np.ndarray, h: float) -> float:
    """max |y_k+1 - y_k| / h: the Lipschitz constant of a piecewise-linear signal sampled at its kinks' grid."""
    return float(np.max(np.abs(np.diff(values.astype(float)))) / h)


def ulp(x: float) -> float:
    return float(np.spacing(abs(x)))
