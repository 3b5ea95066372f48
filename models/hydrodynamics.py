"""Hydrostatics and Morison loads on a small body, linear (Airy) deep-water waves. Stdlib only.

Morison's equation for a body of volume V and frontal area A in a flow of velocity u and
acceleration du/dt while the body itself moves with velocity v and acceleration a:

    F_fluid = 0.5 rho C_d A |u - v| (u - v) + rho (1 + C_a) V du/dt - rho C_a V a

(drag, Froude-Krylov + added-mass inertia from the flow, added mass of the body's own
acceleration). The paper treats these as the disturbance F_dist of Eq. (16).
Units: rho [kg/m3], A [m2], V [m3], u, v [m/s], du/dt, a [m/s2], forces [N].
"""

from __future__ import annotations

import math

from gripforce.kinematics import GRAVITY


def sphere_volume(diameter: float) -> float:
    """pi d^3 / 6 [m3]."""
    return math.pi * diameter ** 3 / 6.0


def sphere_frontal_area(diameter: float) -> float:
    """pi d^2 / 4 [m2]."""
    return math.pi * diameter ** 2 / 4.0


def net_weight(mass: float, volume: float, rho: float, g: float = GRAVITY) -> float:
    """Weight minus buoyancy (m - rho V) g [N] (positive: sinks)."""
    return (mass - rho * volume) * g


def morison_drag(rho: float, c_d: float, area: float, relative_velocity: float) -> float:
    """Drag 0.5 rho C_d A |u| u [N] along one axis for relative flow velocity u [m/s]."""
    return 0.5 * rho * c_d * area * abs(relative_velocity) * relative_velocity


def morison_drag_2d(rho: float, c_d: float, area: float, ux: float, uy: float) -> tuple[float, float]:
    """Quadratic drag 0.5 rho C_d A |u| u [N] of a planar relative velocity (u_x, u_y) [m/s]."""
    speed = math.hypot(ux, uy)
    k = 0.5 * rho * c_d * area * speed
    return k * ux, k * uy


def morison_inertia(rho: float, c_a: float, volume: float, flow_acceleration: float) -> float:
    """Flow inertia force rho (1 + C_a) V du/dt [N] (Froude-Krylov + added mass)."""
    return rho * (1.0 + c_a) * volume * flow_acceleration


def added_mass_force(rho: float, c_a: float, volume: float, acceleration: float) -> float:
    """Added-mass part rho C_a V a [N] alone (the force to accelerate the entrained water)."""
    return rho * c_a * volume * acceleration


def deep_water_wavenumber(period: float, g: float = GRAVITY) -> float:
    """k = omega^2 / g [1/m] (deep-water dispersion), omega = 2 pi / T [rad/s]."""
    omega = 2.0 * math.pi / period
    return omega * omega / g


def wave_orbital(amplitude: float, period: float, depth: float, t: float, x: float = 0.0,
                 g: float = GRAVITY) -> tuple[float, float, float, float]:
    """Airy deep-water orbital velocity and local acceleration at depth z = ``depth`` <= 0 [m].

    Surface elevation a cos(k x - omega t); u_x = a omega e^{k z} cos(k x - omega t),
    u_y = a omega e^{k z} sin(k x - omega t). Returns (u_x, u_y [m/s], du_x/dt, du_y/dt [m/s2]).
    """
    omega = 2.0 * math.pi / period
    k = deep_water_wavenumber(period, g)
    amp = amplitude * omega * math.exp(k * depth)
    phase = k * x - omega * t
    c, s = math.cos(phase), math.sin(phase)
    return amp * c, amp * s, amp * omega * s, -amp * omega * c
