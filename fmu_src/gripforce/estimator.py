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

Every function runs on floats or, element-wise, on numpy arrays given the numpy backend. For
the FMU, :func:`compile_estimate` traces :func:`estimate` into straight-line scalar code that
performs the same floating-point operations (``backend.TracingBackend``): one source of the
equations for the FMU, the offline numpy path and the tests.
"""

from __future__ import annotations

import copy
import math
from typing import Callable, Sequence

from . import linalg, status
from .backend import SCALAR, Backend, Tape, TracingBackend
from .kinematics import Kinematics

SLIP_MARGIN_CAP = 1000.0
"""slip_margin [1] reported when the load is (nearly) zero: finite, and far above any safety factor."""

ABSURD_CURRENT_FACTOR = 10.0
"""A current beyond this multiple of its sensor full scale I_max is rejected as invalid."""


class EstimatorParameters:
    """Parameters of the chain; per-joint values are sequences of length n.

    k_t [N.m/A], r [1], eta [1], tau_c [N.m] (Coulomb, while moving), tau_s [N.m] (static
    band half-width at standstill), b [N.m.s/rad], qd_standstill [rad/s], I_max [A] (sensor full scale), I_jaw_max [A],
    mu [1], safety_factor [1], k_t_jaw [N.m/A], r_jaw [1], eta_jaw [1], G_jaw [1/m], tau_c_jaw [N.m],
    finger normals n1, n2 (unit vectors in the tool frame) [1], link_net_weights [N],
    estimate_moment (use the full 3-row Jacobian), sigma_threshold [m], damping_max [m],
    friction_memory (at standstill, keep the Coulomb friction of the joint's last motion).

    Derived once per parameter set (the FMU builds a new object whenever a parameter changes):
    ``has_link_weights`` (self-weight compensation on, Eq. 16), ``current_limits`` and
    ``jaw_current_limit`` [A] (ABSURD_CURRENT_FACTOR times the sensor full scale).
    ``vector()`` and ``structure`` serve :func:`compile_estimate`.
    """

    def __init__(self, *, k_t, r, eta, tau_c, tau_s, b, qd_standstill, I_max, I_jaw_max, mu, safety_factor,
                 k_t_jaw, r_jaw, eta_jaw, G_jaw, tau_c_jaw, n1, n2, link_net_weights, estimate_moment,
                 sigma_threshold, damping_max, friction_memory=False):
        self.k_t, self.r, self.eta = tuple(k_t), tuple(r), tuple(eta)
        self.tau_c, self.tau_s, self.b = tuple(tau_c), tuple(tau_s), tuple(b)
        self.qd_standstill, self.I_max, self.I_jaw_max = qd_standstill, tuple(I_max), I_jaw_max
        self.mu, self.safety_factor = mu, safety_factor
        self.k_t_jaw, self.r_jaw, self.eta_jaw, self.G_jaw = k_t_jaw, r_jaw, eta_jaw, G_jaw
        self.tau_c_jaw = tau_c_jaw
        self.n1, self.n2 = tuple(n1), tuple(n2)
        self.link_net_weights = tuple(link_net_weights)
        self.estimate_moment = bool(estimate_moment)
        self.friction_memory = bool(friction_memory)
        self.sigma_threshold, self.damping_max = sigma_threshold, damping_max
        self.has_link_weights = any(w != 0.0 for w in self.link_net_weights)
        self.current_limits = tuple(ABSURD_CURRENT_FACTOR * i_max for i_max in self.I_max)
        self.jaw_current_limit = ABSURD_CURRENT_FACTOR * I_jaw_max

    TRACED = ("k_t", "r", "eta", "tau_c", "tau_s", "b", "qd_standstill", "I_max", "I_jaw_max", "mu",
              "safety_factor", "k_t_jaw", "r_jaw", "eta_jaw", "G_jaw", "tau_c_jaw", "n1", "n2", "link_net_weights",
              "sigma_threshold", "damping_max")
    """The numbers :func:`compile_estimate`'s function takes at run time (``vector()``)."""

    def vector(self) -> tuple:
        """The TRACED fields flattened: the ``parameters`` argument of a compiled estimate."""
        flat = []
        for field in self.TRACED:
            value = getattr(self, field)
            flat.extend(value) if isinstance(value, tuple) else flat.append(value)
        return tuple(flat)

    @property
    def structure(self) -> tuple:
        """What a compiled estimate is specific to, besides the arm: the switches and the sizes."""
        sizes = []
        for field in self.TRACED:
            value = getattr(self, field)
            sizes.append(len(value) if isinstance(value, tuple) else None)
        return self.estimate_moment, self.has_link_weights, self.friction_memory, tuple(sizes)


def motor_torque(current, k_t):
    """Eq. (8): tau_m = k_t I [N.m] from motor current I [A]."""
    return k_t * current


def joint_torque(tau_m, qd, r, eta, qd_standstill, xp: Backend = SCALAR):
    """Eq. (9) with the direction of power flow: joint torque tau [N.m].

    Motoring (tau_m qd > 0): tau = eta r tau_m. Back-driven (tau_m qd < 0): the load drives
    the motor and the gear loses power the other way, tau = r tau_m / eta. At standstill
    (|qd| < qd_standstill [rad/s]) no power flows and the paper's Eq. (9) is used.
    """
    back_driven = (abs(qd) >= qd_standstill) & (tau_m * qd < 0.0)
    return xp.where(back_driven, tau_m * (r / eta), tau_m * (eta * r))


def friction_torque(qd, tau_c, b, qd_standstill, xp: Backend = SCALAR):
    """Eq. (10) friction model tau_f = tau_c sign(qd) + b qd [N.m] while moving, 0 at standstill."""
    return xp.where(abs(qd) >= qd_standstill, tau_c * xp.sign(qd) + b * qd, 0.0)


def torque_interval(tau_m, qd, r, eta, tau_c, tau_s, qd_standstill, xp: Backend = SCALAR):
    """How far the true effective torque may lie below and above the Eq. (10) estimate [N.m].

    Returns (below, above), both >= 0. At standstill (|qd| < qd_standstill) the joint holds any
    friction torque in [-tau_s, +tau_s], and the resting gear passes any joint torque between
    eta r tau_m (Eq. 9, the point estimate) and r tau_m / eta (the back-driven value), since no
    power flows to fix the direction. While the joint moves, the Stribeck friction against the
    motion lies between tau_c (the point estimate) and the break-away tau_s.
    """
    moving = abs(qd) >= qd_standstill
    gear_spread = tau_m * (r * (1.0 / eta - eta))
    stribeck = tau_s - tau_c
    below = xp.where(moving, xp.where(qd > 0.0, stribeck, 0.0), tau_s + xp.maximum(-gear_spread, 0.0))
    above = xp.where(moving, xp.where(qd < 0.0, stribeck, 0.0), tau_s + xp.maximum(gear_spread, 0.0))
    return below, above


def last_motion_direction(previous, qd, qd_standstill, xp: Backend = SCALAR):
    """The direction (+1, -1; 0 before any motion) of a joint's most recent motion, after a sample qd."""
    return xp.where(abs(qd) >= qd_standstill, xp.sign(qd), previous)


def held_friction(qd, tau_c, last_direction, qd_standstill, xp: Backend = SCALAR):
    """Friction a joint at rest still holds from its last motion: tau_c in that direction [N.m].

    A joint that stops keeps the Coulomb friction it was overcoming (stiction holds the state,
    and a position controller keeps the current it had), so with ``friction_memory`` the
    standstill point estimate uses tau_f = tau_c d instead of the paper's tau_f = 0. The
    interval [W_min, W_max] does not depend on it: the same box of possible torques.
    """
    return xp.where(abs(qd) >= qd_standstill, 0.0, tau_c * last_direction)


def damped_pseudoinverse_transpose(jacobian: list[list], sigma_threshold, damping_max, xp: Backend = SCALAR,
                                    det_gram=None):
    """Eq. (7): A = (J J^T + lambda^2 I)^-1 J, so that F = A tau_eff solves J^T F = tau_eff.

    For full row rank J and lambda = 0 this is the Moore-Penrose pseudoinverse of J^T (the
    exact inverse when J is square). Near a singular pose the smallest singular value
    sigma_min of J [m] falls below sigma_threshold [m]; then the damping of Nakamura and
    Hanafusa (1986) / Chiaverini (1997), lambda^2 = (1 - (sigma_min/sigma_threshold)^2)
    damping_max^2, bounds the gain at the cost of a biased estimate.

    det(J J^T) (``det_gram`` if the caller has it) comes from the Cauchy-Binet formula
    (``linalg.gram_determinant``), so sigma_min and det(J J^T + lambda^2 I) keep full accuracy
    near the singular pose.

    Returns (A, sigma_min, damped).
    """
    gram = linalg.gram(jacobian)
    if det_gram is None:
        det_gram = linalg.gram_determinant(jacobian)
    sigma_min = xp.sqrt(xp.maximum(linalg.min_eigenvalue_symmetric(gram, xp, det=det_gram), 0.0))
    damped = sigma_min < sigma_threshold
    ratio = sigma_min / sigma_threshold
    damping_sq = xp.where(damped, (1.0 - ratio * ratio) * (damping_max * damping_max), 0.0)
    inverse = linalg.inverse_symmetric(linalg.add_to_diagonal(gram, damping_sq),
                                       det=linalg.det_shifted_symmetric(gram, det_gram, damping_sq))
    return linalg.matmul(inverse, jacobian), sigma_min, damped


def load_interval(force_map: list[list], tau_eff: Sequence, band: Sequence, xp: Backend = SCALAR, centre=None):
    """[W_min, W_max] [N]: range of |f| = |A_f tau| over tau_i in [tau_eff_i - band_i, tau_eff_i + band_i].

    f = A_f tau is affine in tau, so the image of the box is a zonogon with centre c (``centre``
    if the caller has it, else A_f tau_eff) and generators g_j = band_j A_f[:, j]; its 2^n
    corners pair up as c + d and c - d, d = g_1 +- g_2 ... +- g_n. W_max is the largest corner
    norm, sqrt(|c|^2 + max_d (|d|^2 + 2 |c.d|)). W_min is the distance from the origin to the
    zonogon, max(0, max_u (u.c - sum_j |u.g_j|)), where the maximum over unit vectors u is
    attained at an edge normal (u perpendicular to some g_k; u and -u together give
    (|g_k x c| - sum_j |g_k x g_j|) / |g_k|) or at the direction u = w / |w| of the corner w
    nearest the origin (of each pair c +- d only the nearer corner, c - sign(c.d) d, can be
    that one); every candidate u gives a valid lower bound. With every band zero the zonogon
    is the point c and W_min = W_max = |c| (the candidates are then not evaluated). Planar
    forces only.
    """
    if len(force_map) != 2:
        raise NotImplementedError("load_interval is implemented for planar (2-component) forces")
    row_x, row_y = force_map
    n = len(tau_eff)
    if centre is None:
        centre = (linalg.dot(row_x, tau_eff), linalg.dot(row_y, tau_eff))
    cx, cy = centre
    gx, gy = [], []
    for a, b, half_width in zip(row_x, row_y, band):
        gx.append(a * half_width)
        gy.append(b * half_width)
    halves = [(gx[0], gy[0])]
    for j in range(1, n):
        a, b = gx[j], gy[j]
        longer = []
        for dx, dy in halves:
            longer += ((dx + a, dy + b), (dx - a, dy - b))
        halves = longer
    cc = cx * cx + cy * cy
    cd, spans = [], []
    for dx, dy in halves:
        c_d = cx * dx + cy * dy
        cd.append(c_d)
        spans.append(dx * dx + dy * dy + 2.0 * abs(c_d))
    w_max = xp.sqrt(cc + xp.largest(spans))

    def lower_bound():
        # x + (x == 0.0) below: x, or 1.0 where x is 0 (the numerator is then 0 too), with plain
        # operators, so for floats and arrays alike.
        sqrt = xp.sqrt
        crossing = [None] * n  # sum_{j != k} |g_k x g_j|
        for j in range(n):
            for k in range(j + 1, n):
                a = abs(gx[j] * gy[k] - gy[j] * gx[k])
                crossing[j] = a if crossing[j] is None else crossing[j] + a
                crossing[k] = a if crossing[k] is None else crossing[k] + a
        candidates = [0.0]
        for k in range(n):
            a, b = gx[k], gy[k]
            norm = sqrt(a * a + b * b)
            numerator = abs(a * cy - b * cx)
            if n > 1:
                numerator = numerator - crossing[k]
            candidates.append(numerator / (norm + (norm == 0.0)))
        for (dx, dy), c_d in zip(halves, cd):
            # Of the corners c + d and c - d only the nearer one, w = c - s d with s = sign(c.d),
            # can be the point of Z nearest the origin; the farther one is skipped. The
            # numerator |w| f(w/|w|) is formed from w itself, so its rounding error scales with |w|.
            s = 2.0 * (c_d >= 0.0) - 1.0
            wx, wy = cx - s * dx, cy - s * dy
            numerator = wx * cx + wy * cy
            for a, b in zip(gx, gy):
                numerator = numerator - abs(wx * a + wy * b)
            norm = sqrt(wx * wx + wy * wy)
            candidates.append(numerator / (norm + (norm == 0.0)))
        return xp.largest(candidates)

    no_band = band[0] == 0.0
    for j in range(1, n):
        no_band = no_band & (band[j] == 0.0)
    return xp.where_else(no_band, w_max, lower_bound), w_max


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
    # f . (R(phi) n) = n_x (c f_x + s f_y) + n_y (c f_y - s f_x)
    along_x, along_y = c * fx + s * fy, c * fy - s * fx
    f_n1 = n1_tool[0] * along_x + n1_tool[1] * along_y
    f_n2 = n2_tool[0] * along_x + n2_tool[1] * along_y
    return f_n1, f_n2, f_n1 + f_n2


def jaw_squeeze_force(current_jaw, k_t_jaw, r_jaw, eta_jaw, G_jaw, tau_c_jaw=0.0, xp: Backend = SCALAR):
    """Gripper actuator channel: F_g = G_jaw (eta_jaw r_jaw k_t_jaw I_jaw - tau_c_jaw sign(I_jaw)) [N].

    Eqs. (8), (9) for the jaw drive, then G_jaw [1/m], the force per unit drive-output torque
    (2 pi / lead for a lead screw). tau_c_jaw [N.m] is the drive's Coulomb friction at its
    output, which the motor overcame while the jaw closed and which the friction-locked jaw
    keeps holding (0: the bare chain F_g = G_jaw eta_jaw r_jaw k_t_jaw I_jaw).
    """
    return G_jaw * (current_jaw * (eta_jaw * r_jaw * k_t_jaw) - tau_c_jaw * xp.sign(current_jaw))


def slip_margin(mu, grip_force, load, xp: Backend = SCALAR):
    """mu F_g / W [1]: how many times the friction the grasp offers exceeds the load (Eq. 12).

    A jaw that pushes open (F_g < 0) offers no friction; a zero load gives SLIP_MARGIN_CAP.
    """
    holding = mu * xp.maximum(grip_force, 0.0)
    return xp.where(load * SLIP_MARGIN_CAP > holding, holding / xp.maximum(load, 1e-300), SLIP_MARGIN_CAP)


def manipulability(positional_jacobian: list[list], xp: Backend = SCALAR, det_gram=None):
    """Yoshikawa (1985) manipulability sqrt(det(J_p J_p^T)) [m2] of the 2 x n positional Jacobian.

    det(J_p J_p^T) (``det_gram`` if the caller has it) by Cauchy-Binet
    (``linalg.gram_determinant``): accurate near singular poses.
    """
    if det_gram is None:
        det_gram = linalg.gram_determinant(positional_jacobian)
    return xp.sqrt(xp.maximum(det_gram, 0.0))


_OUTPUT_NAMES: dict = {}


def _output_names(n: int) -> tuple:
    """Keys of :func:`estimate`'s result for n joints, in the order it fills them."""
    names = _OUTPUT_NAMES.get(n)
    if names is None:
        names = _OUTPUT_NAMES[n] = (
            *(f"tau[{i + 1}]" for i in range(n)), *(f"tau_eff[{i + 1}]" for i in range(n)),
            "F_x", "F_y", "M_z", "W", "W_min", "W_max", "F_g_required", "F_g", "F_n1", "F_n2", "F_n_sum",
            "slip_margin", "grip_secure", "manipulability", "sigma_min", "status")
    return names


def estimate(q: Sequence, qd: Sequence, current: Sequence, current_jaw, p: EstimatorParameters,
             arm: Kinematics, xp: Backend = SCALAR, last_direction: Sequence | None = None) -> dict:
    """The whole chain, inputs q [rad], qd [rad/s], I [A], I_jaw [A] -> outputs by FMU name.

    Keys are the FMU output names (``tau[1]``, ``F_x``, ``W_min``, ...); ``status`` holds the
    flags the computation itself raises (NEAR_SINGULAR, CURRENT_SATURATED). ``last_direction``
    (per joint, see :func:`last_motion_direction`) is used when ``p.friction_memory`` is set.
    """
    n = arm.n_joints
    qd_standstill = p.qd_standstill
    tau, tau_eff, below, above = [], [], [], []
    saturated = abs(current_jaw) >= p.I_jaw_max
    for i in range(n):
        qd_i, current_i = qd[i], current[i]
        tau_m = motor_torque(current_i, p.k_t[i])
        tau_i = joint_torque(tau_m, qd_i, p.r[i], p.eta[i], qd_standstill, xp)
        tau.append(tau_i)
        friction = friction_torque(qd_i, p.tau_c[i], p.b[i], qd_standstill, xp)
        low, high = torque_interval(tau_m, qd_i, p.r[i], p.eta[i], p.tau_c[i], p.tau_s[i], qd_standstill, xp)
        if p.friction_memory:
            held = held_friction(qd_i, p.tau_c[i], last_direction[i], qd_standstill, xp)
            friction, low, high = friction + held, low - held, high + held
        tau_eff.append(tau_i - friction)
        below.append(low)
        above.append(high)
        saturated = saturated | (abs(current_i) >= p.I_max[i])

    if p.has_link_weights:  # Eq. (16): the load is what remains after the arm's own net weight
        tau_g = arm.gravity_torque(q, p.link_net_weights, xp)
        tau_load = [t - g for t, g in zip(tau_eff, tau_g)]
    else:
        tau_load = tau_eff

    jacobian = arm.jacobian(q, xp)
    n_force = arm.n_force_rows
    positional = jacobian[:n_force]
    det_positional = linalg.gram_determinant(positional)
    if p.estimate_moment:
        force_from_torque, sigma_min, damped = damped_pseudoinverse_transpose(
            jacobian, p.sigma_threshold, p.damping_max, xp)
    else:
        force_from_torque, sigma_min, damped = damped_pseudoinverse_transpose(
            positional, p.sigma_threshold, p.damping_max, xp, det_gram=det_positional)
    wrench = linalg.matvec(force_from_torque, tau_load)
    f_x, f_y = wrench[0], wrench[1]
    moment = wrench[n_force] if p.estimate_moment else 0.0 * f_x

    load = xp.sqrt(f_x * f_x + f_y * f_y)
    box_centre = [t + 0.5 * (high - low) for t, low, high in zip(tau_load, below, above)]
    box_half_width = [0.5 * (low + high) for low, high in zip(below, above)]
    w_min, w_max = load_interval(force_from_torque[:n_force], box_centre, box_half_width, xp)
    f_n1, f_n2, f_n_sum = finger_normal_forces((f_x, f_y), p.n1, p.n2, sum(q), xp)
    grip_force = jaw_squeeze_force(current_jaw, p.k_t_jaw, p.r_jaw, p.eta_jaw, p.G_jaw, p.tau_c_jaw, xp)
    margin = slip_margin(p.mu, grip_force, load, xp)

    return dict(zip(_output_names(n), (
        *tau, *tau_eff,
        f_x, f_y, moment,
        load, w_min, w_max,
        required_grip_force(load, p.mu, p.safety_factor),
        grip_force,
        f_n1, f_n2, f_n_sum,
        margin,
        margin >= p.safety_factor,
        manipulability(positional, xp, det_gram=det_positional),
        sigma_min,
        xp.where(damped, status.NEAR_SINGULAR, 0) + xp.where(saturated, status.CURRENT_SATURATED, 0),
    )))


def compile_estimate(p: EstimatorParameters, arm: Kinematics, names: Sequence[str] | None = None,
                     geometry: "tuple[Callable[[dict], Kinematics], Sequence[str]] | None" = None):
    """:func:`estimate` for one arm and parameter structure, as a plain scalar function.

    Returns ``f(q, qd, current, current_jaw, parameters, last_direction) -> tuple`` of the outputs named in
    ``names`` (default: every key of :func:`estimate`'s result, in its order), where
    ``parameters`` is ``EstimatorParameters.vector()`` of any parameter set with the same
    ``structure`` as ``p``. ``f`` is generated by running :func:`estimate` once on traced values
    (``backend.TracingBackend``): it performs the scalar path's floating-point operations in the
    same order, so its results are bit-identical to ``estimate(..., xp=SCALAR)``, at a fraction of
    the cost (no loops, lists or calls). The FMU steps with it; ``f.source`` holds the generated code.

    The arm's geometry is built in, unless ``geometry = (factory, parameter_names)`` is given: then
    the arm is ``factory({name: traced value})`` and ``f`` takes a seventh argument ``geometry``,
    the values of ``parameter_names`` in that order (``arm`` only gives the joint count), so one
    function serves every geometry. The factory must build the arm from the values without
    branching on them.
    """
    n = arm.n_joints
    tape = Tape()
    q = [tape.input(f"q{i}") for i in range(n)]
    qd = [tape.input(f"qd{i}") for i in range(n)]
    current = [tape.input(f"I{i}") for i in range(n)]
    current_jaw = tape.input("I_jaw")
    last_direction = [tape.input(f"d{i}") for i in range(n)]
    traced = copy.copy(p)
    parameter_names = []
    for field in EstimatorParameters.TRACED:
        value = getattr(p, field)
        if isinstance(value, tuple):
            inputs = tuple(tape.input(f"{field}_{i}") for i in range(len(value)))
            parameter_names += [v.name for v in inputs]
        else:
            inputs = tape.input(field)
            parameter_names.append(inputs.name)
        setattr(traced, field, inputs)
    arguments = {"q": [v.name for v in q], "qd": [v.name for v in qd], "current": [v.name for v in current],
                 "current_jaw": current_jaw.name, "parameters": parameter_names,
                 "last_direction": [v.name for v in last_direction]}
    if geometry is not None:
        factory, geometry_names = geometry
        geometry_inputs = [tape.input(f"geometry_{i}") for i in range(len(geometry_names))]
        arm = factory(dict(zip(geometry_names, geometry_inputs)))
        arguments["geometry"] = [v.name for v in geometry_inputs]
    out = estimate(q, qd, current, current_jaw, traced, arm, TracingBackend(), last_direction)
    names = tuple(out) if names is None else tuple(names)
    return tape.function("estimate_compiled", arguments, [out[name] for name in names])


_COMPILED: dict = {}
_COMPILED_KEEP = 32


def compiled_estimate(p: EstimatorParameters, arm: Kinematics, names: Sequence[str], arm_key, geometry=None):
    """:func:`compile_estimate`, memoised in this process by (``arm_key``, ``p.structure``, ``names``).

    ``arm_key`` identifies the arm's geometry (e.g. its parameter values), or with ``geometry``
    (see :func:`compile_estimate`) the arm family (e.g. the geometry parameter names). Another
    parameter set of the same structure (a tunable changed mid-run, a state restored, a new
    instance) reuses the function, which takes the parameter values as an argument.
    """
    key = (tuple(arm_key), p.structure, tuple(names), geometry is not None)
    compiled = _COMPILED.get(key)
    if compiled is None:
        compiled = compile_estimate(p, arm, names, geometry)
        if len(_COMPILED) >= _COMPILED_KEEP:
            _COMPILED.pop(next(iter(_COMPILED)))
        _COMPILED[key] = compiled
    return compiled


def input_problems(q: Sequence, qd: Sequence, current: Sequence, current_jaw, p: EstimatorParameters,
                   qd_max: float) -> list[tuple[str, float, str]]:
    """Inputs the chain must refuse (scalar path): (name, value, reason) for each bad one."""
    if _plausible(q, qd, current, current_jaw, p, qd_max):
        return []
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
        limit = p.current_limits[i]
        if math.isfinite(value) and abs(value) > limit:
            problems.append((f"I[{i + 1}]", value, f"|I| > {ABSURD_CURRENT_FACTOR:g} I_max = {limit} A"))
    if math.isfinite(current_jaw) and abs(current_jaw) > p.jaw_current_limit:
        limit = p.jaw_current_limit
        problems.append(("I_jaw", current_jaw, f"|I_jaw| > {ABSURD_CURRENT_FACTOR:g} I_jaw_max = {limit} A"))
    return problems


def _plausible(q, qd, current, current_jaw, p: EstimatorParameters, qd_max: float) -> bool:
    """True if :func:`input_problems` has nothing to report (the common case, checked cheaply).

    ``not abs(x) <= limit`` is true for NaN, infinities and values beyond the limit alike.
    """
    for value in q:
        if not -math.inf < value < math.inf:
            return False
    for value in qd:
        if not abs(value) <= qd_max:
            return False
    for value, limit in zip(current, p.current_limits):
        if not abs(value) <= limit:
            return False
    return abs(current_jaw) <= p.jaw_current_limit
