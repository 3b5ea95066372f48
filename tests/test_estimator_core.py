"""The estimator's equations against hand-derived values and physical invariants (core, floats)."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from scipy.optimize import minimize

from gripforce import estimator, status
from gripforce.estimator_variables import default_values, estimator_parameters
from gripforce.kinematics import PlanarSerialArm, link_net_weights
from cosim import paper_reference as paper

ARM = PlanarSerialArm(paper.LINK_LENGTHS)


def params(**overrides):
    values = default_values()
    values.update(overrides)
    return estimator_parameters(values)


def test_jacobian_row_y_matches_eq_29_by_hand():
    q1, q2, q3 = paper.Q_RAD
    l1, l2, l3 = paper.LINK_LENGTHS
    by_hand = [l1 * math.cos(q1) + l2 * math.cos(q1 + q2) + l3 * math.cos(q1 + q2 + q3),
               l2 * math.cos(q1 + q2) + l3 * math.cos(q1 + q2 + q3),
               l3 * math.cos(q1 + q2 + q3)]
    assert ARM.jacobian(paper.Q_RAD)[1] == pytest.approx(by_hand, rel=1e-15)
    assert by_hand == pytest.approx([0.5025, 0.3293, 0.1554], abs=5e-5)


def test_jacobian_is_the_derivative_of_forward_kinematics():
    q = [0.3, -0.8, 1.1]
    jac = np.array(ARM.jacobian(q))
    h = 1e-7
    for j in range(3):
        dq = list(q)
        dq[j] += h
        numeric = (np.array(ARM.forward(dq)) - np.array(ARM.forward(q))) / h
        assert numeric == pytest.approx(jac[:, j], abs=1e-6)


def test_motor_to_joint_torque_eqs_8_9_motoring_and_back_driven():
    k_t, r, eta = 0.2, 100.0, 0.8
    tau_m = estimator.motor_torque(2.0, k_t)
    assert tau_m == pytest.approx(0.4)
    assert estimator.joint_torque(tau_m, 0.0, r, eta, 0.005) == pytest.approx(32.0)
    assert estimator.joint_torque(tau_m, 0.1, r, eta, 0.005) == pytest.approx(32.0)
    assert estimator.joint_torque(tau_m, -0.1, r, eta, 0.005) == pytest.approx(50.0)


def test_friction_eq_10_moving_and_at_standstill():
    assert estimator.friction_torque(0.2, 3.0, 0.5, 0.005) == pytest.approx(3.1)
    assert estimator.friction_torque(-0.2, 3.0, 0.5, 0.005) == pytest.approx(-3.1)
    assert estimator.friction_torque(0.001, 3.0, 0.5, 0.005) == 0.0

def test_torque_interval_at_standstill_and_while_moving():
    r, eta, tau_c, tau_s = 100.0, 0.8, 3.0, 4.0
    tau_m = 0.5  # eta r tau_m = 40 N.m, r tau_m / eta = 62.5 N.m
    below, above = estimator.torque_interval(tau_m, 0.001, r, eta, tau_c, tau_s, 0.005)
    assert (below, above) == pytest.approx((4.0, 4.0 + 22.5))
    below, above = estimator.torque_interval(-tau_m, 0.0, r, eta, tau_c, tau_s, 0.005)
    assert (below, above) == pytest.approx((4.0 + 22.5, 4.0))
    assert estimator.torque_interval(tau_m, 0.2, r, eta, tau_c, tau_s, 0.005) == pytest.approx((1.0, 0.0))
    assert estimator.torque_interval(tau_m, -0.2, r, eta, tau_c, tau_s, 0.005) == pytest.approx((0.0, 1.0))


def test_paper_torques_map_to_paper_force_and_required_grip():
    p = params()
    exact_tau = [-100.0 * j for j in ARM.jacobian(paper.Q_RAD)[1]]
    currents = [t / (p.eta[i] * p.r[i] * p.k_t[i]) for i, t in enumerate(exact_tau)]
    out = estimator.estimate(paper.Q_RAD, [0.0] * 3, currents, 0.0, p, ARM)
    assert out["F_x"] == pytest.approx(0.0, abs=1e-10)
    assert out["F_y"] == pytest.approx(-100.0, rel=1e-12)
    assert out["W"] == pytest.approx(100.0, rel=1e-12)
    assert out["F_g_required"] == pytest.approx(200.0, rel=1e-12)
    assert out["status"] == status.OK


def test_moving_joints_subtract_friction_and_give_a_point_interval():
    p = params()
    force = (12.0, -80.0)
    jac = ARM.jacobian(paper.Q_RAD)
    tau_load = [force[0] * jac[0][i] + force[1] * jac[1][i] for i in range(3)]
    qd = [0.1, -0.2, 0.3]
    currents = []
    for i in range(3):
        tau_joint = tau_load[i] + p.tau_c[i] * math.copysign(1.0, qd[i]) + p.b[i] * qd[i]
        tau_m = tau_joint / (p.eta[i] * p.r[i]) if tau_joint * qd[i] > 0 else tau_joint * p.eta[i] / p.r[i]
        currents.append(tau_m / p.k_t[i])
    out = estimator.estimate(paper.Q_RAD, qd, currents, 0.0, p, ARM)
    assert (out["F_x"], out["F_y"]) == pytest.approx(force, rel=1e-10)
    assert out["W_min"] == pytest.approx(out["W"], rel=1e-12)
    assert out["W_max"] == pytest.approx(out["W"], rel=1e-12)


def test_load_interval_bounds_are_tight_against_brute_force():
    rng = random.Random(7)
    for _ in range(20):
        force_map = [[rng.uniform(-5, 5) for _ in range(3)] for _ in range(2)]
        tau = [rng.uniform(-10, 10) for _ in range(3)]
        band = [rng.uniform(0, 4) for _ in range(3)]
        w_min, w_max = estimator.load_interval(force_map, tau, band)
        a, c, d = np.array(force_map), np.array(tau), np.array(band)

        def norm(s):
            return np.linalg.norm(a @ (c + d * s))

        best = min(minimize(norm, x0=rng_start, bounds=[(-1, 1)] * 3, method="L-BFGS-B").fun
                   for rng_start in np.random.default_rng(1).uniform(-1, 1, (8, 3)))
        samples = np.random.default_rng(2).uniform(-1, 1, (4000, 3))
        norms = np.linalg.norm((a @ (c[:, None] + d[:, None] * samples.T)), axis=0)
        assert w_min <= norms.min() + 1e-9 and norms.max() <= w_max + 1e-9
        assert w_min == pytest.approx(best, abs=1e-6)
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        assert w_max == pytest.approx(max(norm(s) for s in corners), rel=1e-12)


def test_static_interval_contains_every_load_a_resting_joint_allows():
    """At rest the gear passes e r tau_m for any e in [eta, 1/eta] and the joint holds +-tau_s."""
    p = params()
    jac = ARM.jacobian(paper.Q_RAD)
    rng = np.random.default_rng(3)
    for true_force in (np.array([20.0, -60.0]), np.array([0.0, -100.0]), np.array([-35.0, 10.0])):
        for _ in range(300):
            held = rng.uniform(-1, 1, 3) * np.array(p.tau_s)
            transmission = rng.uniform(np.array(p.eta), 1.0 / np.array(p.eta))
            tau_true = np.array(jac[:2]).T @ true_force
            tau_m = (tau_true + held) / (transmission * np.array(p.r))
            currents = [tau_m[i] / p.k_t[i] for i in range(3)]
            out = estimator.estimate(paper.Q_RAD, [0.0] * 3, currents, 0.0, p, ARM)
            assert out["W_min"] - 1e-9 <= np.linalg.norm(true_force) <= out["W_max"] + 1e-9


def test_moving_interval_contains_every_stribeck_friction():
    p = params(**{f"tau_s[{i}]": 12.0 for i in (1, 2, 3)})
    jac = ARM.jacobian(paper.Q_RAD)
    rng = np.random.default_rng(4)
    true_force = np.array([15.0, -70.0])
    qd = [0.05, -0.1, 0.2]
    for _ in range(300):
        u = rng.uniform(0, 1, 3)
        tau_joint = np.array(jac[:2]).T @ true_force
        currents = []
        for i in range(3):
            friction = math.copysign(p.tau_c[i] + u[i] * (p.tau_s[i] - p.tau_c[i]), qd[i]) + p.b[i] * qd[i]
            motor = tau_joint[i] + friction
            tau_m = motor / (p.eta[i] * p.r[i]) if motor * qd[i] > 0 else motor * p.eta[i] / p.r[i]
            currents.append(tau_m / p.k_t[i])
        out = estimator.estimate(paper.Q_RAD, qd, currents, 0.0, p, ARM)
        assert out["W_min"] - 1e-9 <= np.linalg.norm(true_force) <= out["W_max"] + 1e-9


def test_singular_pose_is_damped_flagged_and_finite():
    stretched = [0.0, 0.0, 0.0]
    p = params()
    out = estimator.estimate(stretched, [0.0] * 3, [1.0, 0.5, 0.2], 0.0, p, ARM)
    assert out["status"] & status.NEAR_SINGULAR
    assert out["sigma_min"] == pytest.approx(0.0, abs=1e-12)
    assert all(math.isfinite(v) for v in out.values())
    # The damped solution of J^T F = tau still recovers the observable vertical component.
    jac = ARM.jacobian(stretched)
    tau = [-100.0 * jac[1][i] for i in range(3)]
    currents = [t / (p.eta[i] * p.r[i] * p.k_t[i]) for i, t in enumerate(tau)]
    out = estimator.estimate(stretched, [0.0] * 3, currents, 0.0, p, ARM)
    lam2 = p.damping_max ** 2
    gram_yy = sum(j * j for j in jac[1])
    assert out["F_y"] == pytest.approx(-100.0 * gram_yy / (gram_yy + lam2), rel=1e-12)
    assert out["F_x"] == pytest.approx(0.0, abs=1e-12)


def test_gravity_torque_by_hand_for_two_links():
    arm = PlanarSerialArm([0.4, 0.3])
    q = [math.radians(30), math.radians(-60)]
    w1, w2 = 10.0, 6.0
    x1 = 0.4 * math.cos(q[0])
    tau2 = w2 * 0.15 * math.cos(q[0] + q[1])
    tau1 = w1 * 0.5 * x1 + w2 * (x1 + 0.15 * math.cos(q[0] + q[1]))
    assert arm.gravity_torque(q, [w1, w2]) == pytest.approx([tau1, tau2], rel=1e-14)


def test_self_weight_compensation_removes_the_arms_own_weight():
    masses, volumes = (3.0, 2.5, 1.5), (0.0012, 0.001, 0.0006)
    values = default_values()
    for i in range(3):
        values[f"m_link[{i + 1}]"], values[f"V_link[{i + 1}]"] = masses[i], volumes[i]
    p = estimator_parameters(values)
    weights = link_net_weights(masses, volumes, 1025.0)
    assert weights[0] == pytest.approx((3.0 - 1025.0 * 0.0012) * 9.80665)
    tau_g = ARM.gravity_torque(paper.Q_RAD, weights)
    jac = ARM.jacobian(paper.Q_RAD)
    tau_joint = [tau_g[i] - 100.0 * jac[1][i] for i in range(3)]
    currents = [t / (p.eta[i] * p.r[i] * p.k_t[i]) for i, t in enumerate(tau_joint)]
    out = estimator.estimate(paper.Q_RAD, [0.0] * 3, currents, 0.0, p, ARM)
    assert out["F_y"] == pytest.approx(-100.0, rel=1e-12)


def test_opposing_finger_normals_cannot_see_the_squeeze():
    p = params()
    for force in [(0.0, -100.0), (30.0, 40.0), (-5.0, 2.0)]:
        f_n1, f_n2, total = estimator.finger_normal_forces(force, p.n1, p.n2, 0.7)
        assert f_n1 == pytest.approx(-f_n2)
        assert total == pytest.approx(0.0, abs=1e-12)
    # Tool frame rotated by +90 deg: tool y axis is world -x.
    f_n1, _, _ = estimator.finger_normal_forces((10.0, 0.0), (0.0, 1.0), (0.0, -1.0), math.pi / 2)
    assert f_n1 == pytest.approx(-10.0)


def test_jaw_channel_and_slip_margin():
    p = params()
    grip = estimator.jaw_squeeze_force(1.0, p.k_t_jaw, p.r_jaw, p.eta_jaw, p.G_jaw)
    assert grip == pytest.approx(12.0 * 0.7 * 39.27 * 0.209)
    with_friction = estimator.jaw_squeeze_force(3.0, 0.209, 39.27, 0.7, 12.0, tau_c_jaw=3.102)
    assert with_friction == pytest.approx(12.0 * (0.7 * 39.27 * 0.209 * 3.0 - 3.102))
    assert estimator.slip_margin(0.5, 200.0, 100.0) == pytest.approx(1.0)
    assert estimator.slip_margin(0.5, -50.0, 100.0) == 0.0
    assert estimator.slip_margin(0.5, 200.0, 0.0) == estimator.SLIP_MARGIN_CAP
    assert estimator.required_friction_coefficient(100.0, 147.0) == pytest.approx(0.68, abs=5e-3)


def test_manipulability_of_a_2r_arm_is_l1_l2_sin_q2():
    arm = PlanarSerialArm([0.4, 0.3])
    for q2 in (0.2, 1.0, 2.5, -0.7):
        jac = arm.jacobian([0.3, q2])
        assert estimator.manipulability(jac[:2]) == pytest.approx(0.4 * 0.3 * abs(math.sin(q2)), rel=1e-12)


def test_full_jacobian_estimates_the_tool_moment():
    p = params(estimate_moment=True)
    wrench = (15.0, -70.0, 2.5)
    jac = ARM.jacobian(paper.Q_RAD)
    tau = [sum(jac[k][i] * wrench[k] for k in range(3)) for i in range(3)]
    currents = [t / (p.eta[i] * p.r[i] * p.k_t[i]) for i, t in enumerate(tau)]
    out = estimator.estimate(paper.Q_RAD, [0.0] * 3, currents, 0.0, p, ARM)
    assert (out["F_x"], out["F_y"], out["M_z"]) == pytest.approx(wrench, rel=1e-10)


def test_current_saturation_is_flagged_not_hidden():
    p = params()
    out = estimator.estimate(paper.Q_RAD, [0.0] * 3, [p.I_max[0], 0.0, 0.0], 0.0, p, ARM)
    assert out["status"] & status.CURRENT_SATURATED
    problems = estimator.input_problems(paper.Q_RAD, [0.0] * 3, [1e9, float("nan"), 0.0], 0.0, p, 10.0)
    assert [name for name, _, _ in problems] == ["I[2]", "I[1]"]


def test_friction_memory_keeps_the_last_motions_coulomb_friction_at_rest():
    """A joint that moved up and stopped still holds +tau_c: the load is recovered exactly."""
    p = params(friction_memory=True)
    force = (0.0, -100.0)
    jac = ARM.jacobian(paper.Q_RAD)
    tau_load = [force[1] * jac[1][i] for i in range(3)]
    directions = [1.0, -1.0, 1.0]
    currents = [(tau_load[i] + p.tau_c[i] * directions[i]) / (p.eta[i] * p.r[i] * p.k_t[i]) for i in range(3)]
    at_rest = [0.0] * 3
    remembered = estimator.estimate(paper.Q_RAD, at_rest, currents, 0.0, p, ARM, last_direction=directions)
    assert remembered["F_y"] == pytest.approx(-100.0, rel=1e-12) and remembered["F_x"] == pytest.approx(0, abs=1e-9)
    paper_rule = estimator.estimate(paper.Q_RAD, at_rest, currents, 0.0, params(), ARM)
    assert abs(paper_rule["F_y"] + 100.0) > 5.0
    assert (remembered["W_min"], remembered["W_max"]) == pytest.approx((paper_rule["W_min"], paper_rule["W_max"]))
    state = [0.0, 1.0, -1.0]
    assert [estimator.last_motion_direction(d, v, p.qd_standstill) for d, v in zip(state, [0.2, 0.0, 1e-6])] == [
        1.0, 1.0, -1.0]
