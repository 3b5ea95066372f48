"""Offline design of the drive trains with python-control (build time only, needs numpy/control).

Per drive axis (joint or jaw) the linear part is the DC motor + rigid gear + viscous loss,

    L dI/dt     = V - R I - k_e r w                       (armature, back-EMF at the motor)
    J_eq dw/dt  = eta r k_t I - b_eq w + d                (Eqs. 8, 9 at standstill efficiency)
    dtheta/dt   = w

with output-side speed w [rad/s], angle theta [rad], J_eq = J_load + r^2 J_m [kg.m2],
b_eq = b_v + r^2 b_m [N.m.s/rad] and d [N.m] the output-side torque that the run time adds:
minus the load torque, minus Coulomb/Stribeck friction, plus the direction-of-power-flow
correction (eta_eff - eta) r k_t I. Discretised with ``control.c2d`` (ZOH), exact for inputs
held over a substep. A stuck axis (w = 0) follows the locked-rotor model L dI/dt = V - R I.

Controllers (per joint: position P -> velocity PI -> voltage; jaw: force -> current PI ->
voltage) are designed here, discretised with ``control.c2d`` (Tustin) at the step dt, and
checked: closed-loop poles, margins (``control.stability_margins``), bandwidth.

``plant_design(params, dt) -> dict`` exports everything the stdlib run time
(``models.drivetrain.DriveTrainPlant``) needs, as plain floats and lists (JSON-able).

Note: ``control.bandwidth`` (0.10.2) evaluates ``sys(1j w)`` also for discrete systems, i.e.
at z = j w instead of z = exp(j w dt); it is used here on continuous-time loops only, and the
discrete closed loop's bandwidth comes from :func:`discrete_bandwidth`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import control as ct
import numpy as np
from scipy.optimize import brentq

from .parameters import (DriveTrainParams, FrictionParams, GearParams, JawControllerSpec, JawParams,
                         JointControllerSpec, JointParams, MotorParams, PAPER_POSE_DEG, bravo_defaults,
                         params_from_dict)

SCHEMA = "models.drivetrain/1"
DEFAULT_DT = 1.0e-3
"""Controller / communication step [s]."""
DEFAULT_SUBSTEPS = 4
"""Plant substeps per step (internal step dt / 4 = 0.25 ms)."""


# ----------------------------------------------------------------------------- linear plant

def equivalent_inertia(motor: MotorParams, gear: GearParams, J_load: float) -> float:
    """J_eq = J_load + r^2 J_m [kg.m2], output side."""
    return J_load + gear.r ** 2 * motor.J_m


def equivalent_viscous(motor: MotorParams, gear: GearParams, friction: FrictionParams) -> float:
    """b_eq = b_v + r^2 b_m [N.m.s/rad], output side."""
    return friction.b_v + gear.r ** 2 * motor.b_m


def drive_state_space(motor: MotorParams, gear: GearParams, friction: FrictionParams, J_load: float,
                      spring: float = 0.0, damper: float = 0.0) -> ct.StateSpace:
    """Continuous drive model, states/outputs [I, w, theta], inputs [V, d] (module docstring).

    ``spring`` [N.m/rad] and ``damper`` [N.m.s/rad] add an output-side stiffness and damping
    (the jaw in contact with the sample; for analysis only, the run time applies contact as d).
    """
    J_eq = equivalent_inertia(motor, gear, J_load)
    b_eq = equivalent_viscous(motor, gear, friction) + damper
    R, L, k_t, k_e, r, eta = motor.R, motor.L, motor.k_t, motor.k_e, gear.r, gear.eta
    A = [[-R / L, -k_e * r / L, 0.0],
         [eta * r * k_t / J_eq, -b_eq / J_eq, -spring / J_eq],
         [0.0, 1.0, 0.0]]
    B = [[1.0 / L, 0.0], [0.0, 1.0 / J_eq], [0.0, 0.0]]
    return ct.ss(A, B, np.eye(3), np.zeros((3, 2)), inputs=["V", "d"], outputs=["I", "w", "theta"],
                 states=["I", "w", "theta"])


def joint_state_space(joint: JointParams) -> ct.StateSpace:
    """:func:`drive_state_space` of a joint."""
    return drive_state_space(joint.motor, joint.gear, joint.friction, joint.J_load)


def jaw_state_space(jaw: JawParams, in_contact: bool = False) -> ct.StateSpace:
    """:func:`drive_state_space` of the jaw; in contact the sample adds k_c / G^2 [N.m/rad], c_c / G^2."""
    if not in_contact:
        return drive_state_space(jaw.motor, jaw.gear, jaw.friction, jaw.J_load)
    return drive_state_space(jaw.motor, jaw.gear, jaw.friction, jaw.J_load,
                             jaw.contact_stiffness / jaw.G ** 2, jaw.contact_damping / jaw.G ** 2)


def locked_rotor_state_space(motor: MotorParams) -> ct.StateSpace:
    """Armature with the rotor held (w = 0): L dI/dt = V - R I, state/output I [A], input V [V]."""
    return ct.ss([[-motor.R / motor.L]], [[1.0 / motor.L]], [[1.0]], [[0.0]], inputs=["V"], outputs=["I"])


def time_constants(motor: MotorParams, gear: GearParams, friction: FrictionParams, J_load: float) -> dict:
    """Analytic and python-control time constants of one drive [s].

    electrical tau_e = L / R; mechanical tau_m = J_eq R / (eta r^2 k_t k_e + R b_eq) (the
    classic DC-motor time constant with L -> 0); ``poles`` are the two nonzero poles of the
    full model [1/s]; ``tau_e_model`` / ``tau_m_model`` their inverses (fast / slow).
    """
    J_eq = equivalent_inertia(motor, gear, J_load)
    b_eq = equivalent_viscous(motor, gear, friction)
    damping = gear.eta * gear.r ** 2 * motor.k_t * motor.k_e / motor.R + b_eq
    sys = drive_state_space(motor, gear, friction, J_load)
    poles = sorted((p for p in sys.poles() if abs(p) > 1e-9), key=lambda p: abs(p))
    return {
        "tau_e": motor.L / motor.R,
        "tau_m": J_eq / damping,
        "tau_m_model": float(-1.0 / poles[0].real),
        "tau_e_model": float(-1.0 / poles[-1].real),
        "poles": [complex(p) for p in poles],
    }


def discretise(sys: ct.StateSpace, h: float) -> ct.StateSpace:
    """ZOH discretisation with python-control (exact for inputs held over h)."""
    return ct.c2d(sys, h, method="zoh")


# ----------------------------------------------------------------------------- controllers

def pi_controller(kp: float, ki: float, name: str = "pi") -> ct.StateSpace:
    """Continuous PI, u = kp e + ki integral(e): one state, input e, output u."""
    return ct.ss([[0.0]], [[1.0]], [[ki]], [[kp]], inputs=["e"], outputs=["u"], name=name)


def discrete_pi(kp: float, ki: float, dt: float, name: str = "pi") -> ct.StateSpace:
    """:func:`pi_controller` discretised with ``control.c2d`` (Tustin) at dt [s]."""
    return ct.c2d(pi_controller(kp, ki, name), dt, method="tustin", name=name)


def _matrices(sys: ct.StateSpace) -> dict:
    return {"A": np.asarray(sys.A, float).tolist(), "B": np.asarray(sys.B, float).tolist(),
            "C": np.asarray(sys.C, float).tolist(), "D": np.asarray(sys.D, float).tolist()}


def joint_controller_gains(joint: JointParams, spec: JointControllerSpec) -> dict:
    """Velocity PI by pole-zero cancellation on G_v = qd / V ~ K_v / (tau_m s + 1).

    K_v [rad/s/V] is the DC gain of the python-control model, tau_m the slow pole's time
    constant; Kp_v = w_v tau_m / K_v [V.s/rad], Ki_v = w_v / K_v [V/rad]; K_p [1/s] given.
    """
    sys = joint_state_space(joint)
    K_v = float(np.real(ct.dcgain(ct.minreal(ct.ss2tf(sys[1, 0]), verbose=False))))
    tau_m = time_constants(joint.motor, joint.gear, joint.friction, joint.J_load)["tau_m_model"]
    w_v = spec.velocity_crossover
    return {"K_v": K_v, "tau_m": tau_m, "Kp_v": w_v * tau_m / K_v, "Ki_v": w_v / K_v,
            "position_gain": spec.position_gain}


def joint_controller_state_space(gains: dict, dt: float | None = None) -> ct.StateSpace:
    """The whole joint controller as one LTI block: inputs [q_ref, theta, w], output V.

    V = PI(K_p (q_ref - theta) - w) with the PI continuous (dt None) or Tustin at dt.
    """
    pi = (pi_controller if dt is None else (lambda kp, ki, name: discrete_pi(kp, ki, dt, name)))(
        gains["Kp_v"], gains["Ki_v"], "velocity_pi")
    kp = gains["position_gain"]
    gain_row = ct.ss([], [], [], [[kp, -kp, -1.0]], inputs=["q_ref", "theta", "w"], outputs=["e"],
                     dt=pi.dt, name="cascade")
    ctrl = ct.interconnect([gain_row, pi], inputs=["q_ref", "theta", "w"], outputs=["u"],
                           connections=[["velocity_pi.e", "cascade.e"]], name="joint_controller")
    return ctrl


def joint_closed_loop(joint: JointParams, gains: dict, dt: float | None = None) -> ct.StateSpace:
    """Closed loop, inputs [q_ref, d] -> outputs [theta, w, I, V]; continuous (dt None) or discrete.

    The discrete loop uses the plant ZOH-discretised at dt: exactly what the run time computes
    with the controller sampled at dt and the plant stepped with V held (friction off).
    """
    plant = joint_state_space(joint)
    if dt is not None:
        plant = discretise(plant, dt)
    plant = ct.ss(plant.A, plant.B, plant.C, plant.D, dt=plant.dt, inputs=["V", "d"],
                  outputs=["I", "w", "theta"], name="plant")
    ctrl = joint_controller_state_space(gains, dt)
    return ct.interconnect(
        [plant, ctrl],
        connections=[["plant.V", "joint_controller.u"], ["joint_controller.theta", "plant.theta"],
                     ["joint_controller.w", "plant.w"]],
        inplist=["joint_controller.q_ref", "plant.d"], inputs=["q_ref", "d"],
        outlist=["plant.theta", "plant.w", "plant.I", "joint_controller.u"],
        outputs=["theta", "w", "I", "V"], name="joint_loop")


def joint_loop_gain(joint: JointParams, gains: dict, dt: float | None = None, which: str = "input") -> ct.LTI:
    """Open-loop system for margins (SISO state space, no transfer-function round trip).

    ``input``: broken at the motor voltage, L = PI (K_p G_theta + G_w) (both loops at once);
    ``velocity``: inner loop only, L = PI G_w.
    """
    plant = joint_state_space(joint)
    if dt is not None:
        plant = discretise(plant, dt)
    g_w, g_theta = plant[1, 0], plant[2, 0]
    pi = pi_controller(gains["Kp_v"], gains["Ki_v"]) if dt is None else discrete_pi(gains["Kp_v"], gains["Ki_v"], dt)
    if which == "velocity":
        return ct.series(g_w, pi)
    if which == "input":
        return ct.series(ct.parallel(g_theta * gains["position_gain"], g_w), pi)
    raise ValueError(which)


def discrete_bandwidth(sys: ct.LTI, dbdrop: float = -3.0) -> float:
    """First frequency [rad/s] where |T(exp(j w dt))| falls dbdrop [dB] below |T(1)| (discrete SISO)."""
    dc = abs(complex(ct.dcgain(sys)))
    target = dc * 10.0 ** (dbdrop / 20.0)
    nyquist = math.pi / sys.dt
    grid = np.logspace(math.log10(nyquist) - 6.0, math.log10(nyquist) - 1e-9, 1200)
    mag = np.abs(np.asarray(ct.frequency_response(sys, grid).complex).ravel())
    below = np.nonzero(mag < target)[0]
    if below.size == 0:
        return math.inf

    def gap(w):
        return abs(complex(np.asarray(ct.frequency_response(sys, [w]).complex).ravel()[0])) - target

    i = below[0]
    return float(brentq(gap, grid[i - 1], grid[i], xtol=1e-10, rtol=1e-12))


def loop_margins(loop: ct.LTI, w_min: float = 1e-2) -> dict:
    """Gain / phase margins of a discrete SISO loop from its python-control frequency response.

    ``control.stability_margins`` reports the w -> 0 phase of a double-integrator loop (-180
    deg) as a phase crossover; here crossings are searched on a log grid w_min ... Nyquist
    [rad/s] only. Gain margin [dB] = -20 log10 |L| at the phase crossovers (phase = -180 deg
    mod 360, smallest margin wins); phase margin [deg] = 180 + phase at the last gain crossover.
    """
    nyquist = math.pi / loop.dt
    w = np.logspace(math.log10(w_min), math.log10(nyquist) - 1e-6, 4000)
    resp = np.asarray(ct.frequency_response(loop, w).complex).ravel()
    mag, phase = np.abs(resp), np.unwrap(np.angle(resp))
    gains = [np.inf]
    wrapped = (phase + np.pi) / (2.0 * np.pi)
    crossing = np.nonzero(np.floor(wrapped[1:]) != np.floor(wrapped[:-1]))[0]
    phase_cross = [float(w[i]) for i in crossing]
    for i in crossing:
        gains.append(-20.0 * math.log10(mag[i]))
    at_nyquist = complex(np.asarray(ct.frequency_response(loop, [nyquist]).complex).ravel()[0])
    if at_nyquist.real < 0.0 and abs(at_nyquist.imag) <= 1e-9 * max(abs(at_nyquist), 1e-300):
        phase_cross.append(nyquist)  # L(z = -1) real negative: a phase crossover at Nyquist
        gains.append(-20.0 * math.log10(abs(at_nyquist)))
    down = np.nonzero((mag[:-1] >= 1.0) & (mag[1:] < 1.0))[0]
    if down.size:
        i = down[-1]

        def response(freq):
            return complex(np.asarray(ct.frequency_response(loop, [freq]).complex).ravel()[0])

        wgc = float(brentq(lambda f: abs(response(f)) - 1.0, w[i], w[i + 1], xtol=1e-12, rtol=1e-12))
        # unwrapped phase at the crossover: grid phase plus the small wrapped increment
        step = np.angle(response(wgc) / resp[i])
        pm = float(np.degrees(phase[i] + step) % 360.0 - 180.0)
    else:
        pm, wgc = math.inf, math.nan
    return {"gain_margin_db": float(min(gains)), "phase_margin_deg": pm,
            "phase_crossovers": phase_cross, "gain_crossover": wgc}


def joint_loop_analysis(joint: JointParams, spec: JointControllerSpec, dt: float) -> dict:
    """Gains, closed-loop poles and stability, bandwidth q_ref -> q, margins of one joint."""
    gains = joint_controller_gains(joint, spec)
    loop_d = joint_closed_loop(joint, gains, dt)
    loop_c = joint_closed_loop(joint, gains, None)
    poles = loop_d.poles()
    return {
        "gains": gains,
        "closed_loop_poles_abs_max": float(np.max(np.abs(poles))),
        "stable": bool(np.all(np.abs(poles) < 1.0)),
        "continuous_poles_real_max": float(np.max(loop_c.poles().real)),
        "bandwidth": discrete_bandwidth(loop_d[0, 0]),
        "bandwidth_continuous": float(ct.bandwidth(loop_c[0, 0])),
        "velocity_loop": loop_margins(joint_loop_gain(joint, gains, dt, "velocity")),
        "input_loop": loop_margins(joint_loop_gain(joint, gains, dt, "input")),
    }


def jaw_controller_gains(jaw: JawParams, spec: JawControllerSpec) -> dict:
    """Jaw current PI and velocity damping.

    Kp = proportional_fraction R [V/A], Ki = w_i R [V/(A.s)] with R = 1 / |I/V(0)| of the
    locked-rotor model. Velocity damping D [A.s/rad] (I_ref -= D w) gives the jaw-on-sample
    mode (stiffness k = k_c / G^2, inertia J_eq, damping b_eq + c_c / G^2) the damping ratio
    zeta: D = (2 zeta sqrt(k J_eq) - b_eq - c_c / G^2) / (eta r k_t), at least 0.
    """
    R = 1.0 / float(np.real(ct.dcgain(locked_rotor_state_space(jaw.motor))))
    J_eq = equivalent_inertia(jaw.motor, jaw.gear, jaw.J_load)
    b_eq = equivalent_viscous(jaw.motor, jaw.gear, jaw.friction) + jaw.contact_damping / jaw.G ** 2
    k = jaw.contact_stiffness / jaw.G ** 2
    torque_per_amp = jaw.gear.eta * jaw.gear.r * jaw.motor.k_t
    damping = max(0.0, (2.0 * spec.contact_damping_ratio * math.sqrt(k * J_eq) - b_eq) / torque_per_amp)
    return {"Kp": spec.proportional_fraction * R, "Ki": spec.current_crossover * R, "velocity_damping": damping}


def jaw_current_loop_gain(jaw: JawParams, gains: dict, dt: float, mode: str = "locked") -> ct.LTI:
    """Open loop broken at the jaw voltage, L = PI (G_I + D G_w), jaw ``locked``, ``free`` or ``contact``."""
    pi = discrete_pi(gains["Kp"], gains["Ki"], dt)
    if mode == "locked":
        return ct.series(discretise(locked_rotor_state_space(jaw.motor), dt), pi)
    plant = jaw_state_space(jaw, in_contact=(mode == "contact"))
    if mode == "free":  # drop the angle state: it is neither seen nor fed back without the sample
        plant = ct.ss(plant.A[:2, :2], plant.B[:2, :], plant.C[:2, :2], plant.D[:2, :])
    plant = discretise(plant, dt)
    return ct.series(ct.parallel(plant[0, 0], plant[1, 0] * gains["velocity_damping"]), pi)


def jaw_loop_analysis(jaw: JawParams, spec: JawControllerSpec, dt: float) -> dict:
    """Current-loop margins, closed-loop stability and current bandwidth in the three jaw modes."""
    gains = jaw_controller_gains(jaw, spec)
    out = {"gains": gains}
    for mode in ("locked", "free", "contact"):
        loop = jaw_current_loop_gain(jaw, gains, dt, mode)
        poles = ct.feedback(loop, 1).poles()
        out[mode] = {**loop_margins(loop), "stable": bool(np.all(np.abs(poles) < 1.0)),
                     "closed_loop_poles_abs_max": float(np.max(np.abs(poles)))}
    locked = ct.series(discretise(locked_rotor_state_space(jaw.motor), dt),
                       discrete_pi(gains["Kp"], gains["Ki"], dt))
    out["bandwidth"] = discrete_bandwidth(ct.feedback(locked, 1))
    return out


# ----------------------------------------------------------------------------- export

def _drive_entry(motor: MotorParams, gear: GearParams, friction: FrictionParams, J_load: float, h: float) -> dict:
    sys_d = discretise(drive_state_space(motor, gear, friction, J_load), h)
    locked_d = discretise(locked_rotor_state_space(motor), h)
    return {
        "A": np.asarray(sys_d.A, float).tolist(), "B": np.asarray(sys_d.B, float).tolist(),
        "a_locked": float(locked_d.A[0, 0]), "b_locked": float(locked_d.B[0, 0]),
        "R": motor.R, "k_t": motor.k_t, "r": gear.r, "eta": gear.eta,
        "tau_c": friction.tau_c, "tau_s": friction.tau_s, "v_s": friction.v_s, "delta": friction.delta,
        "v_stick": friction.v_stick, "b_eq": equivalent_viscous(motor, gear, friction),
    }


def plant_design(params: DriveTrainParams | dict | None = None, dt: float = DEFAULT_DT,
                 substeps: int = DEFAULT_SUBSTEPS, analyse: bool = True) -> dict:
    """Design, discretise and export the whole plant as a JSON-able dict for ``DriveTrainPlant``.

    dt [s] is the controller / communication step; the drives are stepped at h = dt / substeps
    (ZOH, exact for the linear part); friction, efficiency and contact are held per substep.
    ``analyse`` adds the loop analysis (poles, margins, bandwidth; about a second) under
    ``"analysis"``.
    """
    if params is None:
        params = bravo_defaults()
    elif isinstance(params, dict):
        params = params_from_dict(params)
    if substeps < 1:
        raise ValueError("substeps must be >= 1")
    h = dt / substeps
    joints, analysis = [], {"joints": [], "jaw": None}
    for i, joint in enumerate(params.joints):
        entry = _drive_entry(joint.motor, joint.gear, joint.friction, joint.J_load, h)
        gains = joint_controller_gains(joint, params.joint_controller)
        entry["controller"] = {
            "position_gain": gains["position_gain"], "qd_limit": params.joint_controller.qd_limit,
            "V_max": params.joint_controller.V_max,
            "pi": _matrices(discrete_pi(gains["Kp_v"], gains["Ki_v"], dt)),
        }
        entry["name"] = f"joint{i + 1}"
        joints.append(entry)
        if not analyse:
            continue
        a = joint_loop_analysis(joint, params.joint_controller, dt)
        a["time_constants"] = {k: v for k, v in time_constants(joint.motor, joint.gear, joint.friction,
                                                                 joint.J_load).items() if k != "poles"}
        analysis["joints"].append(a)
    jaw = params.jaw
    jaw_entry = _drive_entry(jaw.motor, jaw.gear, jaw.friction, jaw.J_load, h)
    jaw_gains = jaw_controller_gains(jaw, params.jaw_controller)
    jaw_entry.update({
        "name": "jaw", "G": jaw.G, "contact_stiffness": jaw.contact_stiffness,
        "contact_damping": jaw.contact_damping, "x_contact": jaw.x_contact, "x_open": jaw.x_open,
        "controller": {"friction_feedforward": params.jaw_controller.friction_feedforward,
                       "velocity_damping": jaw_gains["velocity_damping"],
                       "V_max": params.jaw_controller.V_max,
                       "pi": _matrices(discrete_pi(jaw_gains["Kp"], jaw_gains["Ki"], dt))},
    })
    if analyse:
        analysis["jaw"] = jaw_loop_analysis(jaw, params.jaw_controller, dt)
        analysis["jaw"]["time_constants"] = {k: v for k, v in time_constants(
            jaw.motor, jaw.gear, jaw.friction, jaw.J_load).items() if k != "poles"}
    return {
        "schema": SCHEMA, "dt": dt, "substeps": substeps,
        "arm": {"link_lengths": list(params.arm.link_lengths), "link_masses": list(params.arm.link_masses),
                "link_volumes": list(params.arm.link_volumes), "rho_water": params.arm.rho_water},
        "initial_q": [math.radians(a) for a in PAPER_POSE_DEG],
        "joints": joints, "jaw": jaw_entry, "analysis": _jsonable(analysis) if analyse else None,
        "params": params.as_dict(),
    }


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, complex):
        return [value.real, value.imag]
    return value


def save_design(design: dict, path: str | Path) -> Path:
    """Write a :func:`plant_design` dict as JSON (what an FMU ships as a resource)."""
    path = Path(path)
    path.write_text(json.dumps(design, indent=1, allow_nan=True))
    return path


if __name__ == "__main__":  # print the measured design numbers
    d = plant_design()
    print(json.dumps(d["analysis"], indent=1))
