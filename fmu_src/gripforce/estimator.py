"""The grip-force estimation chain of the paper, Eqs. (7)-(22), as pure functions.

Sign convention (used everywhere in this project): ``tau_eff = J(q)^T F`` literally (Eq. 5),
so F = (F_x, F_y, M_z) is the wrench whose joint-space image is the measured effective torque:
the wrench the end-effector exerts on the environment (Siciliano et al., 2009). The currents
that give the paper's Eq. (30) torques (-50.25, -32.93, -15.54) N.m return F = (0, -100) N.

What the arm's joint torques can and cannot observe: they reveal the external load W that
the held object transmits (weight minus buoyancy, pull, hydrodynamic disturbance, Eq. 16).
The squeeze of the two fingers is an internal force; it cancels in the wrench the arm
carries, so it is invisible to the arm. It is measured through the jaw actuator channel
(:func:`jaw_squeeze_force`). The paper's projection onto the finger normals (Eqs. 13-15) is
computed as the paper states it; with opposing normals (n2 = -n1) its sum is zero whatever
the load, which is the internal-force argument in numbers.

A joint at standstill can hold any friction torque in [-tau_s, +tau_s]: the point estimate
then uses tau_f = 0 and the band is carried into the interval [W_min, W_max].

Every function runs on floats or, element-wise, on numpy arrays given the numpy backend.
"""

from __future__ import annotations

import math
from typing import Sequence

from . import linalg, status
from .backend import Backend, SCALAR
from .kinematics import Kinematics

SLIP_MARGIN_CAP = 1000.0
"""slip_margin [1] reported when the load is (nearly) zero: finite, and far above any safety factor."""

ABSURD_CURRENT_FACTOR = 10.0
"""A current beyond this multiple of its sensor full scale I_max is rejected as invalid."""


class EstimatorParameters:
    """Parameters of the chain; per-joint values are sequences of length n.

    k_t [N.m/A], r [1], eta [1], tau_c [N.m] (Coulomb, while moving), tau_s [N.m] (static
    band half-width at standstill), b [N.m.s/rad], qd_standstill [rad/s], I_max [A] (sensor full scale), I_jaw_max [A],
    mu [1], safety_factor [1], k_t_jaw [N.m/A], r_jaw [1], eta_jaw [1], G_jaw [1/m],
    finger normals n1, n2 (unit vectors in the tool frame) [1], link_net_weights [N],
    estimate_moment (use the full 3-row Jacobian), sigma_threshold [m], damping_max [m].
    """

    def __init__(self, *, k_t, r, eta, tau_c, tau_s, b, qd_standstill, I_max, I_jaw_max, mu, safety_factor,
                 k_t_jaw, r_jaw, eta_jaw, G_jaw, n1, n2, link_net_weights, estimate_moment,
                 sigma_threshold, damping_max):
        self.k_t, self.r, self.eta = tuple(k_t), tuple(r), tuple(eta)
        self.tau_c, self.tau_s, self.b = tuple(tau_c), tuple(tau_s), tuple(b)
        self.qd_standstill, self.I_max, self.I_jaw_max = qd_standstill, tuple(I_max), I_jaw_max
        self.mu, self.safety_factor = mu, safety_factor
        self.k_t_jaw, self.r_jaw, self.eta_jaw, self.G_jaw = k_t_jaw, r_jaw, eta_jaw, G_jaw
        self.n1, self.n2 = tuple(n1), tuple(n2)
        self.link_net_weights = tuple(link_net_weights)
        self.estimate_moment = bool(estimate_moment)
        self.sigma_threshold, self.damping_max = sigma_threshold, damping_max


def motor_torque(current, k_t):
    """Eq. (8): tau_m = k_t I [N.m] from motor current I [A]."""
    return k_t * current


def joint_torque(tau_m, qd, r, eta, qd_standstill, xp: Backend = SCALAR):
    """Eq. (9) with the direction of power flow: joint torque tau [N.m].

    Motoring (tau_m qd > 0): tau = eta r tau_m. Back-driven (tau_m qd < 0): the load drives
    the motor and the gear loses power the other way, tau = r tau_m / eta. At standstill
    (|qd| < qd_standstill [rad/s]) no power flows and the paper's Eq. (9) is used.
    """
    moving = xp.abs(qd) >= qd_standstill
    back_driven = xp.logical_and(moving, tau_m * qd < 0.0)
    return xp.where(back_driven, r * tau_m / eta, eta * r * tau_m)


def friction_torque(qd, tau_c, b, qd_standstill, xp: Backend = SCALAR):
    """Eq. (10) friction model tau_f = tau_c sign(qd) + b qd [N.m] while moving, 0 at standstill."""
    moving = xp.abs(qd) >= qd_standstill
    return xp.where(moving, tau_c * xp.sign(qd) + b * qd, 0.0)


def friction_band(qd, tau_s, qd_standstill, xp: Backend = SCALAR):
    """Half-width [N.m] of the friction torque a joint may hold: tau_s at standstill, else 0."""
    return xp.where(xp.abs(qd) >= qd_standstill, 0.0, tau_s)


def damped_pseudoinverse_transpose(jacobian: list[list], sigma_threshold, damping_max, xp: Backend = SCALAR):
    """Eq. (7): A = (J J^T + lambda^2 I)^-1 J, so that F = A tau_eff solves J^T F = tau_eff.

    For full row rank J and lambda = 0 this is the Moore-Penrose pseudoinverse of J^T (the
    exact inverse when J is square). Near a singular pose the smallest singular value
    sigma_min of J [m] falls below sigma_threshold [m]; then the damping of Nakamura and
    Hanafusa (1986) / Chiaverini (1997), lambda^2 = (1 - (sigma_min/sigma_threshold)^2)
    damping_max^2, bounds the gain at the cost of a biased estimate.

    Returns (A, sigma_min, damped).
    """
    gram = linalg.gram(jacobian)
    sigma_min = xp.sqrt(xp.maximum(linalg.min_eigenvalue_symmetric(gram, xp), 0.0))
    damped = sigma_min < sigma_threshold
    ratio = sigma_min / sigma_threshold
    damping_sq = xp.where(damped, (1.0 - ratio * ratio) * damping_max * damping_max, 0.0)
    regularised = [[g + (damping_sq if i == j else 0.0) for j, g in enumerate(row)] for i, row in enumerate(gram)]
    return linalg.matmul(linalg.inverse_symmetric(regularised), jacobian), sigma_min, damped


def load_interval(force_map: list[list], tau_eff: Sequence, band: Sequence, xp: Backend = SCALAR):
    """[W_min, W_max] [N]: range of |f| = |A_f tau| over tau_i in [tau_eff_i - band_i, tau_eff_i + band_i].

    f = A_f tau is affine in tau, so the image of the box is a zonogon with centre c and
    generators g_j = band_j A_f[:, j]. W_max is the largest vertex norm. W_min is the
    distance from the origin to the zonogon, max(0, max_u (u.c - sum_j |u.g_j|)), where the
    maximum over unit vectors u is attained at an edge normal (u perpendicular to some g_j)
    or a vertex direction; every candidate u gives a valid lower bound. Planar forces only.
    """
    if len(force_map) != 2:
        raise NotImplementedError("load_interval is implemented for planar (2-component) forces")
    n = len(tau_eff)
    centre = linalg.matvec(force_map, list(tau_eff))
    generators = [(force_map[0][j] * band[j], force_map[1][j] * band[j]) for j in range(n)]
    vertices = []
    for corner in range(2 ** n):
        vx, vy = centre[0], centre[1]
        for j, (gx, gy) in enumerate(generators):
            s = 1.0 if (corner >> j) & 1 else -1.0
            vx, vy = vx + s * gx, vy + s * gy
        vertices.append((vx, vy))
    w_max = vertices[0][0] * 0.0
    for vx, vy in vertices:
        w_max = xp.maximum(w_max, xp.hypot(vx, vy))

    directions = [(-gy, gx) for gx, gy in generators] + [(gy, -gx) for gx, gy in generators] + vertices
    w_min = w_max * 0.0
    for ux, uy in directions:
        norm = xp.hypot(ux, uy)
        safe = xp.where(norm > 0.0, norm, 1.0)
        ux, uy = ux / safe, uy / safe
        bound = ux * centre[0] + uy * centre[1]
        for gx, gy in generators:
            bound = bound - xp.abs(ux * gx + uy * gy)
        w_min = xp.maximum(w_min, bound)
    return w_min, w_max


def required_grip_force(load, mu, safety_factor=1.0):
    """Eqs. (12), (18): F_g,required = safety_factor W / mu [N] for load W [N]."""
    return safety_factor * load / mu


def required_friction_coefficient(load, grip_force):
    """Eq. (22): mu_min = W / F_g [1], the friction coefficient the grasp needs."""
    return load / grip_force


def finger_normal_forces(force, n1_tool, n2_tool, tool_angle, xp: Backend = SCALAR):
    """Eqs. (13)-(15): F_n1 = f.n1, F_n2 = f.n2 [N] and their sum F_n1 + F_n2 [N].

    The unit normals n1, n2 are given in the tool frame and rotated by the tool angle phi
    [rad]. f is the arm-transmitted force, so with opposing normals the sum is zero: the
    squeeze is not observable from the arm (see the module docstring).
    """
    c, s = xp.cos(tool_angle), xp.sin(tool_angle)
    fx, fy = force

    def project(n):
        return fx * (c * n[0] - s * n[1]) + fy * (s * n[0] + c * n[1])

    f_n1, f_n2 = project(n1_tool), project(n2_tool)
    return f_n1, f_n2, f_n1 + f_n2


def jaw_squeeze_force(current_jaw, k_t_jaw, r_jaw, eta_jaw, G_jaw):
    """Gripper actuator channel: F_g = G_jaw eta_jaw r_jaw k_t_jaw I_jaw [N] (Eqs. 8, 9, 11).

    G_jaw [1/m] is the force per unit drive-output torque (2 pi / lead for a lead screw).
    """
    return G_jaw * eta_jaw * r_jaw * k_t_jaw * current_jaw


def slip_margin(mu, grip_force, load, xp: Backend = SCALAR):
    """mu F_g / W [1]: how many times the friction the grasp offers exceeds the load (Eq. 12).

    A jaw that pushes open (F_g < 0) offers no friction; a zero load gives SLIP_MARGIN_CAP.
    """
    holding = mu * xp.maximum(grip_force, 0.0)
    return xp.where(load * SLIP_MARGIN_CAP > holding, holding / xp.maximum(load, 1e-300), SLIP_MARGIN_CAP)


def manipulability(positional_jacobian: list[list], xp: Backend = SCALAR):
    """Yoshikawa (1985) manipulability sqrt(det(J_p J_p^T)) [m2] of the 2 x n positional Jacobian."""
    return xp.sqrt(xp.maximum(linalg.det_symmetric(linalg.gram(positional_jacobian)), 0.0))


def estimate(q: Sequence, qd: Sequence, current: Sequence, current_jaw, p: EstimatorParameters,
             arm: Kinematics, xp: Backend = SCALAR) -> dict:
    """The whole chain, inputs q [rad], qd [rad/s], I [A], I_jaw [A] -> outputs by FMU name.

    Keys are the FMU output names (``tau[1]``, ``F_x``, ``W_min``, ...); ``status`` holds the
    flags the computation itself raises (NEAR_SINGULAR, CURRENT_SATURATED).
    """
    n = arm.n_joints
    tau, tau_eff, band = [], [], []
    saturated = False
    for i in range(n):
        tau_m = motor_torque(current[i], p.k_t[i])
        tau_i = joint_torque(tau_m, qd[i], p.r[i], p.eta[i], p.qd_standstill, xp)
        tau.append(tau_i)
        tau_eff.append(tau_i - friction_torque(qd[i], p.tau_c[i], p.b[i], p.qd_standstill, xp))
        band.append(friction_band(qd[i], p.tau_s[i], p.qd_standstill, xp))
        saturated = xp.logical_or(saturated, xp.abs(current[i]) >= p.I_max[i])

    saturated = xp.logical_or(saturated, xp.abs(current_jaw) >= p.I_jaw_max)
    tau_g = arm.gravity_torque(q, p.link_net_weights, xp)
    tau_load = [t - g for t, g in zip(tau_eff, tau_g)]

    jacobian = arm.jacobian(q, xp)
    rows = jacobian if p.estimate_moment else jacobian[: arm.n_force_rows]
    force_from_torque, sigma_min, damped = damped_pseudoinverse_transpose(
        rows, p.sigma_threshold, p.damping_max, xp)
    wrench = linalg.matvec(force_from_torque, tau_load)
    force = wrench[: arm.n_force_rows]
    moment = wrench[arm.n_force_rows] if p.estimate_moment else 0.0 * force[0]

    load = xp.hypot(force[0], force[1])
    w_min, w_max = load_interval(force_from_torque[: arm.n_force_rows], tau_load, band, xp)
    tool_angle = sum(q)
    f_n1, f_n2, f_n_sum = finger_normal_forces(force, p.n1, p.n2, tool_angle, xp)
    grip_force = jaw_squeeze_force(current_jaw, p.k_t_jaw, p.r_jaw, p.eta_jaw, p.G_jaw)
    margin = slip_margin(p.mu, grip_force, load, xp)

    out = {}
    for i in range(n):
        out[f"tau[{i + 1}]"] = tau[i]
        out[f"tau_eff[{i + 1}]"] = tau_eff[i]
    out["F_x"], out["F_y"], out["M_z"] = force[0], force[1], moment
    out["W"], out["W_min"], out["W_max"] = load, w_min, w_max
    out["F_g_required"] = required_grip_force(load, p.mu, p.safety_factor)
    out["F_g"] = grip_force
    out["F_n1"], out["F_n2"], out["F_n_sum"] = f_n1, f_n2, f_n_sum
    out["slip_margin"] = margin
    out["grip_secure"] = margin >= p.safety_factor
    out["manipulability"] = manipulability(jacobian[: arm.n_force_rows], xp)
    out["sigma_min"] = sigma_min
    out["status"] = (xp.where(damped, status.NEAR_SINGULAR, 0)
                     + xp.where(saturated, status.CURRENT_SATURATED, 0))
    return out


def input_problems(q: Sequence, qd: Sequence, current: Sequence, current_jaw, p: EstimatorParameters,
                   qd_max: float) -> list[tuple[str, float, str]]:
    """Inputs the chain must refuse (scalar path): (name, value, reason) for each bad one."""
    problems = []
    for base, values in (("q", q), ("qd", qd), ("I", current)):
        for i, value in enumerate(values):
            if not math.isfinite(value):
                problems.append((f"{base}[{i + 1}]", value, "not finite"))
    if not math.isfinite(current_jaw):
        problems.append(("I_jaw", current_jaw, "not finite"))
    for i, value in enumerate(qd):
        if math.isfinite(value) and abs(value) > qd_max:
            problems.append((f"qd[{i + 1}]", value, f"|qd| > qd_max = {qd_max} rad/s"))
    for i, value in enumerate(current):
        limit = ABSURD_CURRENT_FACTOR * p.I_max[i]
        if math.isfinite(value) and abs(value) > limit:
            problems.append((f"I[{i + 1}]", value, f"|I| > {ABSURD_CURRENT_FACTOR:g} I_max = {limit} A"))
    if math.isfinite(current_jaw) and abs(current_jaw) > ABSURD_CURRENT_FACTOR * p.I_jaw_max:
        limit = ABSURD_CURRENT_FACTOR * p.I_jaw_max
        problems.append(("I_jaw", current_jaw, f"|I_jaw| > {ABSURD_CURRENT_FACTOR:g} I_jaw_max = {limit} A"))
    return problems
