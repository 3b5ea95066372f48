"""True load profiles: the wrench the end-effector exerts on the environment over time. Stdlib only.

Every profile is a frozen dataclass (its parameters, with units) that is called with time
t [s] and returns a :class:`LoadSample` (F_x [N], F_y [N], M_z [N.m], W_true [N]) with
W_true = |(F_x, F_y)| the true load magnitude. Sign convention (project-wide): F is what the
end-effector exerts on the environment (x horizontal, y up); holding a sample of net weight
W means F = (0, +W); the paper's case (Eq. 26) is F = (0, -100) N.

``LOAD_PROFILES`` maps registry names to the classes; ``make_load_profile(name, **params)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from gripforce.kinematics import GRAVITY

from .hydrodynamics import (added_mass_force, morison_drag_2d, morison_inertia, net_weight, sphere_frontal_area,
                            sphere_volume, wave_orbital)


class LoadSample(NamedTuple):
    """True load at one instant."""

    fx: float
    """F_x [N]."""
    fy: float
    """F_y [N]."""
    mz: float
    """M_z [N.m]."""
    w_true: float
    """|(F_x, F_y)| [N], the load W of Eq. (12)."""

    @property
    def wrench(self) -> tuple[float, float, float]:
        """(F_x, F_y, M_z) for the plant."""
        return (self.fx, self.fy, self.mz)


def _sample(fx: float, fy: float, mz: float = 0.0) -> LoadSample:
    return LoadSample(fx, fy, mz, math.hypot(fx, fy))


def _unit(direction_deg: float) -> tuple[float, float]:
    a = math.radians(direction_deg)
    return math.cos(a), math.sin(a)


@dataclass(frozen=True)
class StaticLoad:
    """Constant wrench; the default is the paper's case f = (0, -100) N (Eqs. 17, 26)."""

    fx: float = 0.0
    """F_x [N]."""
    fy: float = -100.0
    """F_y [N]."""
    mz: float = 0.0
    """M_z [N.m]."""

    def __call__(self, t: float) -> LoadSample:
        return _sample(self.fx, self.fy, self.mz)


@dataclass(frozen=True)
class DetachPull:
    """Detaching a sample: the pull ramps linearly to its peak, then drops when the sample comes free.

    pull P(t) = 0 before t_start, P_peak (t - t_start) / (t_free - t_start) up to t_free, then
    P_peak (1 - (t - t_free) / release_time) down to 0. F = W_s e_y + P(t) (cos a, sin a), W_s
    the net weight of the sample held throughout. Default a = -90 deg: the sample is anchored
    above the gripper (e.g. on a net) and pulled down, so at the peak F = (0, -100) N, the
    paper's case (Eqs. 17, 26).
    """

    t_start: float = 1.0
    """Pull starts [s]."""
    t_free: float = 3.0
    """Peak reached, sample comes free [s]."""
    peak_force: float = 100.0
    """P_peak [N] (paper Eq. 17: W = 100 N)."""
    release_time: float = 0.02
    """Time for the pull to fall to zero after the sample comes free [s]."""
    direction_deg: float = -90.0
    """Pull direction a [deg] from +x."""
    sample_net_weight: float = 0.0
    """W_s [N], weight minus buoyancy of the sample (carried before and after)."""

    def pull(self, t: float) -> float:
        """P(t) [N]."""
        if t <= self.t_start:
            return 0.0
        if t <= self.t_free:
            return self.peak_force * (t - self.t_start) / (self.t_free - self.t_start)
        if t <= self.t_free + self.release_time:
            return self.peak_force * (1.0 - (t - self.t_free) / self.release_time)
        return 0.0

    def __call__(self, t: float) -> LoadSample:
        ux, uy = _unit(self.direction_deg)
        p = self.pull(t)
        return _sample(p * ux, self.sample_net_weight + p * uy)


@dataclass(frozen=True)
class LiftThroughWater:
    """A sphere-like sample held and lifted vertically through a current and waves (Morison).

    The end-effector force on the sample (Newton on the sample, body velocity v = (0, v_b),
    acceleration a = (0, a_b), flow u = (U_c + u_wx, u_wy) from the current and Airy waves):

        F = (m + rho C_a V) a + (m - rho V) g e_y - 0.5 rho C_d A |u - v| (u - v) - rho (1 + C_a) V du/dt

    Lift: from depth z_0 at t_start, speed v_lift with half-cosine acceleration and
    deceleration ramps of ramp_time, total lift_time (then at rest). M_z = 0 (held at the
    tool point).
    """

    diameter: float = 0.15
    """Sample diameter d [m] (sphere)."""
    density: float = 1070.0
    """Sample density [kg/m3] (fish-like, manipulators.md)."""
    c_d: float = 0.47
    """Drag coefficient C_d [1] (sphere)."""
    c_a: float = 0.5
    """Added-mass coefficient C_a [1] (sphere)."""
    rho: float = 1025.0
    """Water density [kg/m3]."""
    current: float = 0.3
    """Current U_c along +x [m/s] (assumption)."""
    wave_amplitude: float = 0.5
    """Surface wave amplitude [m] (assumption)."""
    wave_period: float = 6.0
    """Wave period [s] (assumption)."""
    start_depth: float = -5.0
    """z_0 [m] (negative: below the surface)."""
    lift_speed: float = 0.2
    """v_lift [m/s]."""
    t_start: float = 1.0
    """Lift starts [s]."""
    lift_time: float = 10.0
    """Total lift duration [s] (>= 2 ramp_time)."""
    ramp_time: float = 1.0
    """Acceleration / deceleration ramp [s]."""

    def __post_init__(self):
        if self.lift_time < 2.0 * self.ramp_time or self.ramp_time <= 0.0:
            raise ValueError("need ramp_time > 0 and lift_time >= 2 ramp_time")

    @property
    def volume(self) -> float:
        """V [m3]."""
        return sphere_volume(self.diameter)

    @property
    def area(self) -> float:
        """Frontal area A [m2]."""
        return sphere_frontal_area(self.diameter)

    @property
    def mass(self) -> float:
        """m [kg]."""
        return self.density * self.volume

    def lift_motion(self, t: float) -> tuple[float, float, float]:
        """Lift displacement s [m], speed v_b [m/s], acceleration a_b [m/s2] at t [s]."""
        v, tr, T = self.lift_speed, self.ramp_time, self.lift_time
        tau = t - self.t_start
        if tau <= 0.0:
            return 0.0, 0.0, 0.0
        cruise_end = T - tr
        if tau < tr:
            x = math.pi * tau / tr
            return 0.5 * v * (tau - tr / math.pi * math.sin(x)), 0.5 * v * (1.0 - math.cos(x)), \
                0.5 * v * math.pi / tr * math.sin(x)
        if tau < cruise_end:
            return 0.5 * v * tr + v * (tau - tr), v, 0.0
        s_cruise_end = 0.5 * v * tr + v * (cruise_end - tr)
        if tau < T:
            sigma = tau - cruise_end
            x = math.pi * sigma / tr
            return s_cruise_end + 0.5 * v * (sigma + tr / math.pi * math.sin(x)), 0.5 * v * (1.0 + math.cos(x)), \
                -0.5 * v * math.pi / tr * math.sin(x)
        return s_cruise_end + 0.5 * v * tr, 0.0, 0.0

    def flow(self, t: float, depth: float) -> tuple[float, float, float, float]:
        """Flow velocity (u_x, u_y) [m/s] and local acceleration [m/s2] at depth [m], time t [s]."""
        ux, uy, ax, ay = wave_orbital(self.wave_amplitude, self.wave_period, min(depth, 0.0), t)
        return ux + self.current, uy, ax, ay

    def __call__(self, t: float) -> LoadSample:
        s, vb, ab = self.lift_motion(t)
        ux, uy, dux, duy = self.flow(t, self.start_depth + s)
        drag_x, drag_y = morison_drag_2d(self.rho, self.c_d, self.area, ux, uy - vb)
        V = self.volume
        fx = -drag_x - morison_inertia(self.rho, self.c_a, V, dux)
        fy = (self.mass * ab + added_mass_force(self.rho, self.c_a, V, ab)
              + net_weight(self.mass, V, self.rho, GRAVITY) - drag_y - morison_inertia(self.rho, self.c_a, V, duy))
        return _sample(fx, fy)


def slip_onset_time(mu: float, grip_force: float, load_start: float, load_rate: float, t_start: float) -> float:
    """Time [s] at which a load W(t) = W_0 + rate (t - t_start) first exceeds mu F_g (Eqs. 12, 18).

    Slip starts when W > mu F_g: t_slip = t_start + (mu F_g - W_0) / rate, or t_start if the
    preload W_0 [N] already exceeds the friction limit; inf if the load never grows.
    """
    limit = mu * grip_force
    if load_start > limit:
        return t_start
    if load_rate <= 0.0:
        return math.inf
    return t_start + (limit - load_start) / load_rate


@dataclass(frozen=True)
class GripSlip:
    """Load grows until it exceeds the grasp's friction limit mu F_g; the sample slides, then is lost.

    W(t) = W_0 before t_start, W_0 + rate (t - t_start) until the slip onset
    (:func:`slip_onset_time`); then the fingers transmit only kinetic friction mu_k F_g for
    slide_time, after which the sample is gone (W = 0). F = W (cos a, sin a).
    """

    mu: float = 0.5
    """Static finger-object friction coefficient [1] (paper: 0.5)."""
    grip_force: float = 150.0
    """True squeeze F_g [N] (paper: 150-200 N)."""
    load_start: float = 20.0
    """Preload W_0 [N]."""
    load_rate: float = 25.0
    """Load growth [N/s]."""
    t_start: float = 1.0
    """Load starts growing [s]."""
    mu_kinetic: float = 0.4
    """Kinetic friction coefficient while sliding [1] (assumption, <= mu)."""
    slide_time: float = 0.1
    """Sliding duration before the sample is lost [s] (assumption)."""
    direction_deg: float = -90.0
    """Load direction a [deg] from +x (default as the paper's case)."""

    def slip_onset_time(self) -> float:
        """t_slip [s] (analytic)."""
        return slip_onset_time(self.mu, self.grip_force, self.load_start, self.load_rate, self.t_start)

    def load(self, t: float) -> float:
        """W(t) [N]."""
        t_slip = self.slip_onset_time()
        if t < t_slip:
            return self.load_start + self.load_rate * max(0.0, t - self.t_start)
        if t < t_slip + self.slide_time:
            return self.mu_kinetic * self.grip_force
        return 0.0

    def __call__(self, t: float) -> LoadSample:
        ux, uy = _unit(self.direction_deg)
        w = self.load(t)
        return _sample(w * ux, w * uy)


LOAD_PROFILES = {
    "paper_static_100N": StaticLoad,
    "detach_pull": DetachPull,
    "lift_through_water": LiftThroughWater,
    "grip_slip": GripSlip,
}
"""Registry: scenario name -> profile class (call with parameters, then with t)."""


def make_load_profile(name: str, **params):
    """Instantiate the registered profile ``name`` with keyword parameters."""
    try:
        cls = LOAD_PROFILES[name]
    except KeyError:
        raise KeyError(f"unknown load profile {name!r}; known: {sorted(LOAD_PROFILES)}") from None
    return cls(**params)
