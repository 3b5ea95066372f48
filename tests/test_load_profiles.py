"""Load profiles against their formulas, computed independently here.

Run: PYTHONPATH=fmu_src:. python -m pytest tests/test_load_profiles.py
"""

from __future__ import annotations

import math

import pytest

from models import hydrodynamics as hydro
from models.loads import (LOAD_PROFILES, DetachPull, GripSlip, LiftThroughWater, LoadSample, StaticLoad,
                          make_load_profile, slip_onset_time)

G = 9.80665
TIMES = [0.0, 0.5, 1.0, 1.7, 2.999, 3.0, 3.01, 3.2, 3.25, 5.0, 11.3, 20.0]


def test_registry_names_and_factory():
    assert set(LOAD_PROFILES) == {"paper_static_100N", "detach_pull", "lift_through_water", "grip_slip"}
    assert make_load_profile("detach_pull", peak_force=80.0).peak_force == 80.0
    with pytest.raises(KeyError, match="unknown load profile"):
        make_load_profile("no_such_profile")


@pytest.mark.parametrize("name", sorted(LOAD_PROFILES))
def test_every_profile_reports_w_true_as_force_magnitude(name):
    profile = make_load_profile(name)
    for t in TIMES:
        s = profile(t)
        assert isinstance(s, LoadSample)
        assert s.w_true == pytest.approx(math.hypot(s.fx, s.fy), rel=1e-15, abs=1e-15)
        assert s.wrench == (s.fx, s.fy, s.mz)


def test_paper_static_case():
    for t in TIMES:
        assert StaticLoad()(t) == (0.0, -100.0, 0.0, 100.0)  # Eqs. (17), (26)


def test_detach_pull_ramp_peak_release():
    p = DetachPull(t_start=1.0, t_free=3.0, peak_force=100.0, release_time=0.02, direction_deg=-90.0)
    assert p(0.5).w_true == 0.0
    assert p(2.0).fy == pytest.approx(-50.0) and p(2.0).fx == pytest.approx(0.0, abs=1e-12)
    assert p(3.0).fy == pytest.approx(-100.0)  # the paper's case at the peak
    assert p(3.01).fy == pytest.approx(-50.0)
    assert p(3.03).w_true == 0.0
    held = DetachPull(sample_net_weight=2.0, direction_deg=45.0)
    s = held(2.0)
    assert (s.fx, s.fy) == pytest.approx((50.0 / math.sqrt(2.0), 2.0 + 50.0 / math.sqrt(2.0)))
    assert held(10.0).fy == pytest.approx(2.0)


def test_morison_reference_numbers():
    """manipulators.md: 0.15 m sphere in seawater, drag at 0.5 m/s ~ 1.06 N, added mass at 1 m/s2 ~ 0.91 N."""
    d, rho = 0.15, 1025.0
    area, volume = math.pi * d * d / 4.0, math.pi * d ** 3 / 6.0
    assert hydro.sphere_frontal_area(d) == pytest.approx(area) and hydro.sphere_volume(d) == pytest.approx(volume)
    drag = hydro.morison_drag(rho, 0.47, area, 0.5)
    assert drag == pytest.approx(0.5 * rho * 0.47 * area * 0.25, rel=1e-15)
    assert drag == pytest.approx(1.06, abs=0.005)
    assert hydro.morison_drag(rho, 0.47, area, -0.5) == pytest.approx(-drag)
    added = hydro.added_mass_force(rho, 0.5, volume, 1.0)
    assert added == pytest.approx(0.91, abs=0.005)
    assert hydro.morison_inertia(rho, 0.5, volume, 1.0) == pytest.approx(3.0 * added)  # rho (1 + C_a) V
    assert hydro.morison_drag_2d(rho, 0.47, area, 0.3, 0.4) == pytest.approx(
        (0.5 * rho * 0.47 * area * 0.5 * 0.3, 0.5 * rho * 0.47 * area * 0.5 * 0.4))


def test_airy_orbital_velocity_and_acceleration():
    a, T, z, t = 0.5, 6.0, -5.0, 2.3
    w = 2.0 * math.pi / T
    k = w * w / G
    ux, uy, ax, ay = hydro.wave_orbital(a, T, z, t)
    amp = a * w * math.exp(k * z)
    assert (ux, uy) == pytest.approx((amp * math.cos(-w * t), amp * math.sin(-w * t)))
    h = 1e-6  # acceleration is the time derivative of the velocity
    up, dn = hydro.wave_orbital(a, T, z, t + h), hydro.wave_orbital(a, T, z, t - h)
    assert (ax, ay) == pytest.approx(((up[0] - dn[0]) / (2 * h), (up[1] - dn[1]) / (2 * h)), rel=1e-6)


def test_lift_at_rest_in_steady_current_is_net_weight_plus_drag():
    lift = LiftThroughWater(wave_amplitude=0.0, current=0.5)
    d, rho = lift.diameter, lift.rho
    volume, area = math.pi * d ** 3 / 6.0, math.pi * d * d / 4.0
    s = lift(0.5)  # before the lift starts, no waves
    assert s.fx == pytest.approx(-0.5 * rho * lift.c_d * area * 0.25)  # the gripper holds it against the current
    assert s.fy == pytest.approx((lift.density - rho) * volume * G)
    assert s.fx == pytest.approx(-1.06, abs=0.005)


def test_lift_during_motion_against_independent_formula():
    lift = LiftThroughWater()
    rho, c_d, c_a = lift.rho, lift.c_d, lift.c_a
    d = lift.diameter
    volume, area, mass = math.pi * d ** 3 / 6.0, math.pi * d * d / 4.0, lift.density * math.pi * d ** 3 / 6.0
    w = 2.0 * math.pi / lift.wave_period
    k = w * w / G
    for t in (1.4, 5.0, 10.6):
        s_b, v_b, a_b = lift.lift_motion(t)
        z = lift.start_depth + s_b
        amp = lift.wave_amplitude * w * math.exp(k * z)
        ux, uy = lift.current + amp * math.cos(-w * t), amp * math.sin(-w * t)
        dux, duy = amp * w * math.sin(-w * t), -amp * w * math.cos(-w * t)
        rx, ry = ux, uy - v_b
        speed = math.hypot(rx, ry)
        fx = -0.5 * rho * c_d * area * speed * rx - rho * (1 + c_a) * volume * dux
        fy = ((mass + rho * c_a * volume) * a_b + (mass - rho * volume) * G
              - 0.5 * rho * c_d * area * speed * ry - rho * (1 + c_a) * volume * duy)
        got = lift(t)
        assert (got.fx, got.fy, got.mz) == pytest.approx((fx, fy, 0.0), rel=1e-12, abs=1e-12)


def test_lift_motion_profile_is_consistent():
    lift = LiftThroughWater(t_start=1.0, lift_time=10.0, ramp_time=1.0, lift_speed=0.2)
    assert lift.lift_motion(0.0) == (0.0, 0.0, 0.0)
    assert lift.lift_motion(5.0)[1] == pytest.approx(0.2) and lift.lift_motion(5.0)[2] == 0.0
    assert lift.lift_motion(20.0) == pytest.approx((0.2 * 9.0, 0.0, 0.0))  # v (T - t_ramp)
    # s is the integral of v and v of a (trapezoid, fine grid), continuous at the phase joints
    n, t_end = 20000, 12.0
    dt = t_end / n
    s_num = v_num = 0.0
    prev = lift.lift_motion(0.0)
    for i in range(1, n + 1):
        cur = lift.lift_motion(i * dt)
        s_num += 0.5 * (prev[1] + cur[1]) * dt
        v_num += 0.5 * (prev[2] + cur[2]) * dt
        prev = cur
    assert s_num == pytest.approx(prev[0], abs=1e-6) and v_num == pytest.approx(prev[1], abs=1e-6)
    for joint in (2.0, 10.0):
        before, after = lift.lift_motion(joint - 1e-9), lift.lift_motion(joint + 1e-9)
        assert before[:2] == pytest.approx(after[:2], abs=1e-8)


def test_slip_onset_time_analytic_and_profile():
    p = GripSlip(mu=0.5, grip_force=150.0, load_start=20.0, load_rate=25.0, t_start=1.0, mu_kinetic=0.4,
                 slide_time=0.1)
    t_slip = 1.0 + (0.5 * 150.0 - 20.0) / 25.0  # mu F_g = W (Eqs. 12, 18)
    assert p.slip_onset_time() == pytest.approx(3.2) and t_slip == pytest.approx(3.2)
    assert p(0.5).w_true == pytest.approx(20.0)
    assert p(2.0).fy == pytest.approx(-45.0)
    assert p(t_slip - 1e-6).w_true == pytest.approx(75.0, abs=1e-4)
    assert p(t_slip - 1e-6).w_true < 0.5 * 150.0
    assert p(t_slip + 0.05).w_true == pytest.approx(0.4 * 150.0)
    assert p(t_slip + 0.2).w_true == 0.0
    assert slip_onset_time(0.5, 150.0, 90.0, 25.0, 1.0) == 1.0  # preload already too big
    assert slip_onset_time(0.5, 150.0, 20.0, 0.0, 1.0) == math.inf
    # the paper's Eq. (20): W = 100 N, mu = 0.5 needs F_g = 200 N; just below it slips at once
    assert GripSlip(grip_force=199.0, load_start=100.0, load_rate=0.0).slip_onset_time() == 1.0
    assert GripSlip(grip_force=200.0, load_start=100.0, load_rate=0.0).slip_onset_time() == math.inf
