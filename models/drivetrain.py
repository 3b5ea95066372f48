"""Run-time drive-train plant: steps the design's discretised matrices with floats. Stdlib only.

Built from the JSON-able dict of ``models.design.plant_design(params, dt)`` (it may be read
from a JSON resource inside an FMU). Per drive axis (three joints, one jaw) the linear part
x = [I, w, theta] (current [A], output speed [rad/s], output angle [rad]) advances by the ZOH
matrices x+ = A x + B [V, d] at the internal step h = dt / substeps (exact for V and d held
over h). The nonlinear output-side torque d [N.m] is evaluated at the start of each substep
and held over it:

    d = -tau_load - tau_friction + (eta_eff - eta) r k_t I

* gearbox efficiency by direction of power flow (Eq. 9): motoring tau = eta r tau_m,
  back-driven tau = r tau_m / eta; at standstill the gear holds any torque in between (below),
  and the stuck residual is reported against eta r tau_m (Eq. 9);
* friction (``friction``): stuck while the load torque lies within tau_s (+ b_eq v_stick, a
  numerical band of ~6e-5 N.m) of the torque the gear can transmit at rest, any value between
  eta r k_t I and r k_t I / eta (:meth:`DriveAxis.break_away_direction`); then w = 0 is
  enforced and the armature follows the locked-rotor model L dI/dt = V - R I (also ZOH, exact);
  sliding: Coulomb + Stribeck opposing the motion, viscous in the linear part.
  No chattering: a sliding axis whose speed reaches or crosses zero within a substep, or
  creeps inside the standstill band |w| < v_stick, is stuck at w = 0 unless the net torque
  exceeds the break-away torque (a genuine reversal); the same threshold ends a stick;
* joint load torque tau_load = J(q)^T F + tau_g(q) (``arm_statics``) is evaluated once per
  step dt from the step's wrench F and the joint angles at the step start;
* jaw contact: squeeze F_c = k_c (x - x_c) + c_c dx/dt (F_c >= 0, x = theta / G) acts as the
  load torque F_c / G, evaluated per substep.

Controllers run once per step dt with the measurements at the step start (no extra delay).
"""

from __future__ import annotations

import json
import math
from typing import NamedTuple, Sequence

from .arm_statics import ArmStatics
from .friction import breaks_away

SCHEMA = "models.drivetrain/1"


def _clip(value: float, limit: float) -> float:
    return limit if value > limit else (-limit if value < -limit else value)


def _sign(value: float) -> float:
    return 1.0 if value > 0.0 else (-1.0 if value < 0.0 else 0.0)


class DiscretePI:
    """One-state discrete PI from the design (Tustin c2d): x+ = a x + b e, u = c x + d e.

    Output clamped to +-limit [V] (None: no clamp); the state is not advanced while the
    output is clamped and the error would drive it further (conditional-integration anti-windup).
    """

    def __init__(self, matrices: dict, limit: float | None):
        self.a = float(matrices["A"][0][0])
        self.b = float(matrices["B"][0][0])
        self.c = float(matrices["C"][0][0])
        self.d = float(matrices["D"][0][0])
        self.limit = limit
        self.state = 0.0

    def step(self, error: float) -> float:
        """Output u for error e, then advance the state."""
        state, c = self.state, self.c
        raw = c * state + self.d * error
        limit = self.limit
        if limit is None:
            out = raw
        else:  # _clip(raw, limit), inlined
            out = limit if raw > limit else (-limit if raw < -limit else raw)
        if out == raw or (raw - out) * (c * self.b * error) < 0.0:
            self.state = self.a * state + self.b * error
        return out

    def preset(self, output: float) -> None:
        """Set the state so that the output is ``output`` at zero error (bumpless start)."""
        self.state = output / self.c if self.c else 0.0


class DriveAxis:
    """One drive (motor + gear + friction), stepped per substep. Angles/speeds are output side."""

    def __init__(self, entry: dict, friction: bool = True, directional_efficiency: bool = True):
        self.A = [list(map(float, row)) for row in entry["A"]]
        self.B = [list(map(float, row)) for row in entry["B"]]
        self.a_locked = float(entry["a_locked"])
        self.b_locked = float(entry["b_locked"])
        self.R, self.k_t, self.r, self.eta = entry["R"], entry["k_t"], entry["r"], entry["eta"]
        self.tau_c, self.tau_s, self.v_s, self.delta = entry["tau_c"], entry["tau_s"], entry["v_s"], entry["delta"]
        self.v_stick = entry["v_stick"]
        self.tau_break = self.tau_s + entry["b_eq"] * self.v_stick
        """Break-away threshold [N.m]: tau_s plus the viscous torque at the standstill band edge,
        so an axis that creeps into the band with the full tau_s applied comes to rest (and stays)."""
        self.torque_per_amp = self.eta * self.r * self.k_t
        """eta r k_t [N.m/A]: output torque per ampere at standstill (Eqs. 8, 9)."""
        self.friction_on = friction
        self.directional_efficiency = directional_efficiency
        self.current = 0.0
        self.speed = 0.0
        self.angle = 0.0
        self.stuck = friction
        self.direction = 0.0
        self.friction_torque = 0.0
        """Friction torque on the output [N.m] over the last substep (stuck: eta r k_t I - tau_load)."""
        self._constants()

    def _constants(self) -> tuple:
        """The substep's constants as one tuple, derived once from the attributes set in ``__init__``.

        Each product below is the leading factor of the expression it replaces, evaluated the
        same way (``eta * r * tau_m`` is ``(eta * r) * tau_m``), so the arithmetic is unchanged.
        """
        try:
            return self._substep_constants
        except AttributeError:  # first call, or an axis unpickled from a build without the cache
            pass
        eta, r = self.eta, self.r
        eta_back = 1.0 / eta if self.directional_efficiency else eta
        (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = self.A
        (b00, b01), (b10, b11), (b20, b21) = self.B
        constants = (self.k_t, eta * r, eta_back * r, (1.0 / eta - eta) * r, self.tau_break,
                     self.torque_per_amp, self.a_locked, self.b_locked, self.friction_on,
                     self.directional_efficiency, self.tau_c, self.tau_s - self.tau_c, self.v_s, self.delta,
                     self.v_stick, a00, a01, a02, a10, a11, a12, a20, a21, a22, b00, b01, b10, b11, b20, b21)
        self._substep_constants = constants
        return constants

    def hold(self, angle: float, load_torque: float) -> None:
        """Static equilibrium: at rest at ``angle`` [rad], current carrying ``load_torque`` [N.m]."""
        self.angle, self.speed = angle, 0.0
        self.current = load_torque / self.torque_per_amp
        self.stuck = self.friction_on
        self.direction = 0.0
        self.friction_torque = 0.0

    def break_away_direction(self, load_torque: float) -> float:
        """Direction (+1 / -1) in which a resting axis starts to slide, or 0.0 if it holds.

        At standstill the gear transmits any torque between eta r tau_m and r tau_m / eta
        (Eq. 9 for either direction of power flow: the load-dependent part of gear friction),
        and the joint friction holds up to tau_s. The axis moves in the motor's direction when
        the motoring torque beats load and tau_s, against it when the load beats the
        back-driven torque and tau_s; both cannot happen at once (eta < 1).
        """
        tau_m = self.k_t * self.current
        net_motoring = self.eta * self.r * tau_m - load_torque
        s = _sign(tau_m)
        if s == 0.0:
            return _sign(net_motoring) if breaks_away(net_motoring, self.tau_break) else 0.0
        if s * net_motoring > self.tau_break:
            return s
        eta_back = 1.0 / self.eta if self.directional_efficiency else self.eta
        net_back = eta_back * self.r * tau_m - load_torque
        if -s * net_back > self.tau_break:
            return -s
        return 0.0

    def substep(self, voltage: float, load_torque: float) -> None:
        """Advance one internal step h with motor voltage [V] and load torque [N.m] held."""
        self.advance(voltage, load_torque, 1)

    def advance(self, voltage: float, load_torque: float, count: int, contact: tuple | None = None) -> None:
        """``count`` substeps with the voltage [V] held; ``load_torque`` [N.m] held, or with
        ``contact`` = (G, k_c, c_c, x_contact) the jaw contact load F_c / G evaluated per substep
        (:meth:`DriveTrainPlant.contact_force`).

        The same arithmetic as :meth:`break_away_direction` and ``friction.sliding_friction``,
        written out on local variables (one substep is the inner loop of the plant).
        """
        try:
            constants = self._substep_constants
        except AttributeError:  # an axis unpickled from a build without it
            constants = self._constants()
        (k_t, eta_r, eta_back_r, correction_per_nm, tau_break, torque_per_amp, a_locked, b_locked,
         friction_on, directional_efficiency, tau_c, tau_s_minus_c, v_s, delta, v_stick,
         a00, a01, a02, a10, a11, a12, a20, a21, a22, b00, b01, b10, b11, b20, b21) = constants
        current, speed, angle = self.current, self.speed, self.angle
        stuck, moving, friction_torque = self.stuck, self.direction, self.friction_torque
        exp = math.exp
        # the voltage terms B[:, 0] V and b_locked V are the same every substep
        input_0, input_1, input_2, locked_input = b00 * voltage, b10 * voltage, b20 * voltage, b_locked * voltage
        if contact is not None:
            G, k_c, c_c, x_contact = contact
        for _ in range(count):
            if contact is not None:
                penetration = angle / G - x_contact
                if penetration <= 0.0:
                    load_torque = 0.0 / G
                else:
                    force = k_c * penetration + c_c * speed / G
                    load_torque = (force if force > 0.0 else 0.0) / G
            if stuck:
                # break_away_direction(load_torque); s = sign(tau_m) = +-1 multiplies exactly, so
                # s * x > tau_break is written x > tau_break or -x > tau_break
                tau_m = k_t * current
                if tau_m > 0.0:
                    if eta_r * tau_m - load_torque > tau_break:
                        direction = 1.0
                    elif -(eta_back_r * tau_m - load_torque) > tau_break:
                        direction = -1.0
                    else:  # holds
                        friction_torque = torque_per_amp * current - load_torque
                        current = a_locked * current + locked_input
                        continue
                elif tau_m < 0.0:
                    if -(eta_r * tau_m - load_torque) > tau_break:
                        direction = -1.0
                    elif eta_back_r * tau_m - load_torque > tau_break:
                        direction = 1.0
                    else:  # holds
                        friction_torque = torque_per_amp * current - load_torque
                        current = a_locked * current + locked_input
                        continue
                else:  # s = 0 (tau_m zero or NaN)
                    net_motoring = eta_r * tau_m - load_torque
                    if abs(net_motoring) > tau_break:
                        direction = 1.0 if net_motoring > 0.0 else (-1.0 if net_motoring < 0.0 else 0.0)
                    else:
                        direction = 0.0
                    if direction == 0.0:  # holds
                        friction_torque = torque_per_amp * current - load_torque
                        current = a_locked * current + locked_input
                        continue
                stuck = False
                moving = direction
            direction = 1.0 if speed > 0.0 else (-1.0 if speed < 0.0 else 0.0)
            if not direction:
                direction = moving
            tau_m = k_t * current
            correction = 0.0
            if directional_efficiency and tau_m * direction < 0.0:
                correction = correction_per_nm * tau_m  # back-driven, Eq. (9) reversed
            friction = 0.0
            if friction_on and direction != 0.0:
                friction = direction * (tau_c + tau_s_minus_c * exp(-((abs(speed) / v_s) ** delta)))
            d = correction - load_torque - friction
            i, w, th = current, speed, angle
            current = a00 * i + a01 * w + a02 * th + input_0 + b01 * d
            speed = a10 * i + a11 * w + a12 * th + input_1 + b11 * d
            angle = a20 * i + a21 * w + a22 * th + input_2 + b21 * d
            friction_torque = friction
            if friction_on and (speed * direction <= 0.0 or abs(speed) < v_stick):
                # the speed reached (or crossed) zero inside this substep, or creeps inside the
                # standstill band: stick unless the net torque breaks away (again)
                tau_m = k_t * current  # break_away_direction(load_torque), as above
                if tau_m > 0.0:
                    if eta_r * tau_m - load_torque > tau_break:
                        new_direction = 1.0
                    elif -(eta_back_r * tau_m - load_torque) > tau_break:
                        new_direction = -1.0
                    else:
                        new_direction = 0.0
                elif tau_m < 0.0:
                    if -(eta_r * tau_m - load_torque) > tau_break:
                        new_direction = -1.0
                    elif eta_back_r * tau_m - load_torque > tau_break:
                        new_direction = 1.0
                    else:
                        new_direction = 0.0
                else:
                    net_motoring = eta_r * tau_m - load_torque
                    if abs(net_motoring) > tau_break:
                        new_direction = 1.0 if net_motoring > 0.0 else (-1.0 if net_motoring < 0.0 else 0.0)
                    else:
                        new_direction = 0.0
                if new_direction == 0.0:
                    speed, stuck, moving = 0.0, True, 0.0
                else:
                    moving = new_direction
        self.current, self.speed, self.angle = current, speed, angle
        self.stuck, self.direction, self.friction_torque = stuck, moving, friction_torque


class JointController:
    """Position P -> velocity PI -> voltage (design: ``design.joint_controller_gains``)."""

    def __init__(self, entry: dict, saturation: bool = True):
        self.position_gain = entry["position_gain"]
        self.qd_limit = entry["qd_limit"] if saturation else None
        self.pi = DiscretePI(entry["pi"], entry["V_max"] if saturation else None)

    def step(self, q_ref: float, q: float, qd: float) -> float:
        """Motor voltage [V] from position setpoint q_ref [rad], measured q [rad], qd [rad/s]."""
        qd_ref = self.position_gain * (q_ref - q)
        limit = self.qd_limit
        if limit is not None:  # _clip(qd_ref, limit), inlined
            qd_ref = limit if qd_ref > limit else (-limit if qd_ref < -limit else qd_ref)
        return self.pi.step(qd_ref - qd)


class JawController:
    """Squeeze setpoint -> current command (nominal chain + friction feed-forward - damping) -> PI -> V."""

    def __init__(self, entry: dict, saturation: bool = True):
        c = entry["controller"]
        self.G = entry["G"]
        self.torque_per_amp = entry["eta"] * entry["r"] * entry["k_t"]
        self.friction_feedforward = c["friction_feedforward"]
        self.velocity_damping = c["velocity_damping"]
        self.pi = DiscretePI(c["pi"], c["V_max"] if saturation else None)

    def current_reference(self, squeeze_ref: float) -> float:
        """I_ref [A] at standstill: (F_ref / G + sign(F_ref) tau_ff) / (eta r k_t)."""
        return (squeeze_ref / self.G + _sign(squeeze_ref) * self.friction_feedforward) / self.torque_per_amp

    def step(self, squeeze_ref: float, current: float, speed: float) -> float:
        """Jaw motor voltage [V] from the squeeze setpoint [N], jaw current [A], drive speed [rad/s]."""
        sign = 1.0 if squeeze_ref > 0.0 else (-1.0 if squeeze_ref < 0.0 else 0.0)  # current_reference, inlined
        reference = (squeeze_ref / self.G + sign * self.friction_feedforward) / self.torque_per_amp
        return self.pi.step(reference - self.velocity_damping * speed - current)


class PlantOutputs(NamedTuple):
    """Plant outputs at ``time`` [s] (end of the step)."""

    time: float
    q: tuple
    """Joint angles [rad]."""
    qd: tuple
    """Joint speeds [rad/s]."""
    current: tuple
    """Motor currents I [A]."""
    voltage: tuple
    """Motor voltages applied over the last step [V]."""
    load_torque: tuple
    """True load torques J^T F + tau_g applied over the last step [N.m]."""
    friction_torque: tuple
    """True joint friction torques at the last substep [N.m]: sliding, Coulomb + Stribeck; stuck,
    the residual eta r k_t I - tau_load (Eq. 9 at standstill; held by joint and gear friction)."""
    stuck: tuple
    """True where the joint is in static friction (stick)."""
    current_jaw: float
    """Jaw motor current I_jaw [A]."""
    voltage_jaw: float
    """Jaw motor voltage [V]."""
    squeeze_force: float
    """True squeeze (contact) force F_g on the sample [N]."""
    jaw_position: float
    """Jaw closure x [m] (x_contact at first contact, growing when closing)."""
    jaw_stuck: bool

    def flat(self) -> dict:
        """Scalar outputs by name (q_1.., qd_1.., I_1.., V_1.., tau_load_1.., tau_f_1..,
        stuck_1.., I_jaw, V_jaw, F_g_true, x_jaw, jaw_stuck), e.g. for FMU variables."""
        out = {"time": self.time}
        for name, values in (("q", self.q), ("qd", self.qd), ("I", self.current), ("V", self.voltage),
                             ("tau_load", self.load_torque), ("tau_f", self.friction_torque),
                             ("stuck", self.stuck)):
            for i, v in enumerate(values, start=1):
                out[f"{name}_{i}"] = v
        out.update(I_jaw=self.current_jaw, V_jaw=self.voltage_jaw, F_g_true=self.squeeze_force,
                   x_jaw=self.jaw_position, jaw_stuck=self.jaw_stuck)
        return out


class DriveTrainPlant:
    """Three joint drives + jaw drive + controllers + arm statics, a deterministic fixed-step model.

    ``friction=False``, ``directional_efficiency=False`` and ``saturation=False`` switch off
    the nonlinear parts (stick/Coulomb/Stribeck, power-flow efficiency, voltage and speed
    limits); the joints are then exactly the linear design model.
    """

    def __init__(self, design: dict, *, friction: bool = True, directional_efficiency: bool = True,
                 saturation: bool = True):
        if design.get("schema") != SCHEMA:
            raise ValueError(f"not a {SCHEMA} design dict")
        self.dt = float(design["dt"])
        self.substeps = int(design["substeps"])
        arm = design["arm"]
        self.statics = ArmStatics(arm["link_lengths"], arm["link_masses"], arm["link_volumes"], arm["rho_water"])
        self.joints = [DriveAxis(j, friction, directional_efficiency) for j in design["joints"]]
        self.controllers = [JointController(j["controller"], saturation) for j in design["joints"]]
        jaw = design["jaw"]
        self.jaw = DriveAxis(jaw, friction, directional_efficiency)
        self.jaw_controller = JawController(jaw, saturation)
        self.G = jaw["G"]
        self.k_c, self.c_c = jaw["contact_stiffness"], jaw["contact_damping"]
        self.x_contact, self.x_open = jaw["x_contact"], jaw["x_open"]
        self.steps = 0
        self.voltage = [0.0] * len(self.joints)
        self.voltage_jaw = 0.0
        self.load_torque = [0.0] * len(self.joints)
        self.set_equilibrium(design.get("initial_q", [0.0] * len(self.joints)))

    @classmethod
    def from_json(cls, text_or_path: str, **kw) -> "DriveTrainPlant":
        """Build from a JSON string or a path to a JSON file written by ``design.save_design``."""
        text = text_or_path
        if not text_or_path.lstrip().startswith("{"):
            with open(text_or_path, encoding="utf-8") as f:
                text = f.read()
        return cls(json.loads(text), **kw)

    @property
    def time(self) -> float:
        """Simulated time [s] = steps x dt (no float accumulation)."""
        return self.steps * self.dt

    # ------------------------------------------------------------------ initial state
    def set_equilibrium(self, q: Sequence[float], wrench: Sequence[float] = (0.0, 0.0, 0.0),
                        squeeze_force: float = 0.0) -> PlantOutputs:
        """Start at rest in static equilibrium: joints at q [rad] carrying J^T F + tau_g exactly,
        controllers preset (bumpless, q_ref = q), jaw closed on the sample with ``squeeze_force``
        [N] (> 0) or open at x_open. Resets time to 0."""
        self.steps = 0
        self.load_torque = self.statics.load_torque(list(q), list(wrench))
        for axis, ctrl, qi, tau in zip(self.joints, self.controllers, q, self.load_torque):
            axis.hold(float(qi), tau)
            ctrl.pi.preset(axis.R * axis.current)
        self.voltage = [c.pi.c * c.pi.state for c in self.controllers]
        if squeeze_force > 0.0:
            x = self.x_contact + squeeze_force / self.k_c
            self.jaw.hold(x * self.G, 0.0)
            self.jaw.current = self.jaw_controller.current_reference(squeeze_force)
        else:
            self.jaw.hold(self.x_open * self.G, 0.0)
        self.jaw_controller.pi.preset(self.jaw.R * self.jaw.current)
        self.voltage_jaw = self.jaw.R * self.jaw.current
        return self.outputs()

    # ------------------------------------------------------------------ stepping
    def contact_force(self) -> float:
        """Squeeze F_c = max(0, k_c (x - x_c) + c_c dx/dt) [N] while x > x_c, else 0."""
        penetration = self.jaw.angle / self.G - self.x_contact
        if penetration <= 0.0:
            return 0.0
        return max(0.0, self.k_c * penetration + self.c_c * self.jaw.speed / self.G)

    def step(self, q_ref: Sequence[float], squeeze_ref: float, wrench: Sequence[float]) -> PlantOutputs:
        """One step dt: controllers from the current state, then the drives with the true wrench.

        q_ref [rad] joint setpoints, squeeze_ref [N] jaw squeeze setpoint, wrench
        F = (F_x [N], F_y [N], M_z [N.m]) the end-effector exerts on the environment.
        """
        self.advance(q_ref, squeeze_ref, wrench)
        return self.outputs()

    def advance(self, q_ref: Sequence[float], squeeze_ref: float, wrench: Sequence[float]) -> None:
        """:meth:`step` without building the outputs (read them with :meth:`outputs` when needed)."""
        jaw = self.jaw
        voltages = [ctrl.step(qr, axis.angle, axis.speed)
                    for ctrl, axis, qr in zip(self.controllers, self.joints, q_ref)]
        self._advance_voltages(voltages, self.jaw_controller.step(squeeze_ref, jaw.current, jaw.speed), wrench)

    def step_voltages(self, voltages: Sequence[float], jaw_voltage: float,
                      wrench: Sequence[float]) -> PlantOutputs:
        """One step dt with the motor voltages [V] given directly (controllers bypassed)."""
        self._advance_voltages(voltages, jaw_voltage, wrench)
        return self.outputs()

    def _advance_voltages(self, voltages: Sequence[float], jaw_voltage: float, wrench: Sequence[float]) -> None:
        """The drives over one step dt. Within a step the axes do not interact (the joint load
        torques are held over the step, the jaw's contact load depends on the jaw alone), so each
        axis runs its substeps in turn: the same arithmetic as interleaving them substep by substep."""
        self.voltage = voltage = list(voltages)
        self.voltage_jaw = jaw_voltage
        joints, substeps = self.joints, self.substeps
        self.load_torque = load_torque = self.statics.load_torque([a.angle for a in joints], list(wrench))
        for axis, v, tau in zip(joints, voltage, load_torque):
            axis.advance(v, tau, substeps)
        self.jaw.advance(jaw_voltage, 0.0, substeps, (self.G, self.k_c, self.c_c, self.x_contact))
        self.steps += 1

    def outputs(self) -> PlantOutputs:
        """Current outputs (see :class:`PlantOutputs`)."""
        joints, jaw = self.joints, self.jaw
        return PlantOutputs(
            self.steps * self.dt,
            tuple([a.angle for a in joints]),
            tuple([a.speed for a in joints]),
            tuple([a.current for a in joints]),
            tuple(self.voltage),
            tuple(self.load_torque),
            tuple([a.friction_torque for a in joints]),
            tuple([a.stuck for a in joints]),
            jaw.current,
            self.voltage_jaw,
            self.contact_force(),
            jaw.angle / self.G,
            jaw.stuck,
        )
