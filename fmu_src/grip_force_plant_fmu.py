"""FMU adapter: GripForcePlant, the manipulator's drive trains (3 joints + jaw) with controllers.

Designed and discretised with python-control at build time (``models.design``); the FMU
steps the exported matrices with floats (``models.drivetrain``, shipped as
``gripforce_models``), reading the design from resources/plant_design.json.
"""

import base64
import json
import os
import pickle
import random

import gripforce
from gripforce.fmi_slave import TabledSlave
from gripforce_models.drivetrain import DriveTrainPlant
from gripforce_models.plant_variables import N, plant_variables, setpoint



class GripForcePlant(TabledSlave):
    author = "gripforce contributors"
    license = "MIT"
    version = gripforce.__version__
    description = ("Bravo-class manipulator drive trains: DC motors, gearboxes with direction-dependent "
                   "efficiency, Stribeck/stick friction, PI position/velocity control, jaw squeeze control, "
                   "arm statics tau = J^T F + tau_g. Input F: the wrench the end-effector exerts on the environment.")
    table = plant_variables()

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        with open(os.path.join(self.resources, "plant_design.json"), encoding="utf-8") as f:
            self.design = json.load(f)
        self.dt = self.design["dt"]
        self.plant = None
        self.output_vrs = {name: self.vr[name] for name in (v.name for v in self.table if v.causality == "output")}
        vr = self.output_vrs
        self._wrench_vrs = tuple(self.vr[n] for n in ("F_x", "F_y", "M_z"))
        self._joint_vrs = tuple(tuple(vr[f"{name}[{i}]"] for name in ("q", "qd", "I", "V", "tau_load", "tau_f"))
                                for i in range(1, N + 1))
        """Per joint: value references of q, qd, I, V, tau_load, tau_f (the order _publish writes them)."""
        self._jaw_vrs = (vr["I_jaw"], vr["F_g_true"], vr["x_jaw"])
        self._q_ref_cache = [None, None]

    def get_real(self, vrs):
        """``TabledSlave.get_real`` without a ``float()`` per value: pythonfmu converts each with
        ``PyFloat_AsDouble``, which gives the same double for every number the plant holds
        (floats from its arithmetic and the FMI setters, numeric start values)."""
        values = self.values
        return [values[vr] for vr in vrs]

    def _wrench(self):
        return [self.values[self.vr[n]] for n in ("F_x", "F_y", "M_z")]

    def exit_initialization_mode(self):
        problems = self.parameter_problems()
        if problems:
            for problem in problems:
                self.log_error(f"{self.instance_name}: {problem}")
            return
        p = self.named_values("parameter")
        design = self.design
        if not p["self_weight"]:
            arm = dict(design["arm"], link_masses=[0.0] * N, link_volumes=[0.0] * N)
            design = dict(design, arm=arm)
        self.plant = DriveTrainPlant(design, friction=p["friction"],
                                     directional_efficiency=p["directional_efficiency"])
        self.q_start = [p[f"q_start[{i}]"] for i in range(1, N + 1)]
        self.q_end = [p[f"q_end[{i}]"] for i in range(1, N + 1)]
        self.move = (p["t_move_start"], p["t_move_duration"])
        self.squeeze_ref = p["squeeze_ref"]
        self.noise = p["current_noise"]
        self.rng = random.Random(p["noise_seed"])
        self._q_ref_cache = [None, None]
        self._publish(self.plant.set_equilibrium(self.q_start, self._wrench(), self.squeeze_ref))

    def do_step(self, current_time, step_size):
        plant = self.plant
        if plant is None:
            self.log_error(f"{self.instance_name}: not initialized (invalid parameters)")
            return False
        dt = self.dt
        n = round(step_size / dt)
        if n < 1 or abs(n * dt - step_size) > 1e-9 * dt:
            self.log_error(f"{self.instance_name}: step size {step_size!r} s is not a multiple of the plant's "
                           f"internal step {self.dt} s")
            return False
        values = self.values
        f_x, f_y, m_z = wrench = [values[vr] for vr in self._wrench_vrs]
        if not (f_x == f_x and abs(f_x) < 1e9 and f_y == f_y and abs(f_y) < 1e9 and m_z == m_z and abs(m_z) < 1e9):
            self.log_error(f"{self.instance_name}: input wrench {wrench!r} is not finite")
            return False
        squeeze_ref = self.squeeze_ref
        for k in range(1, n + 1):
            plant.advance(self._q_ref(current_time + k * dt), squeeze_ref, wrench)
        self._publish_state()
        return True

    def _q_ref(self, t):
        """setpoint(t, ...); before the move and after it the setpoint is constant, so it is kept."""
        t_start, duration = self.move
        x = (t - t_start) / duration  # the first operation of setpoint()
        regime = 0 if x <= 0.0 else (1 if x >= 1.0 else None)
        if regime is None:
            return setpoint(t, self.q_start, self.q_end, t_start, duration)
        cached = self._q_ref_cache[regime]
        if cached is None:  # blend is exactly 0 (x <= 0) or 1 (x >= 1) for every such t
            cached = self._q_ref_cache[regime] = setpoint(t, self.q_start, self.q_end, t_start, duration)
        return cached

    def _measured(self, current):
        return current + self.rng.gauss(0.0, self.noise) if self.noise > 0.0 else current

    def _publish(self, out):
        values, vr = self.values, self.output_vrs
        for i in range(N):
            values[vr[f"q[{i + 1}]"]] = out.q[i]
            values[vr[f"qd[{i + 1}]"]] = out.qd[i]
            values[vr[f"I[{i + 1}]"]] = self._measured(out.current[i])
            values[vr[f"V[{i + 1}]"]] = out.voltage[i]
            values[vr[f"tau_load[{i + 1}]"]] = out.load_torque[i]
            values[vr[f"tau_f[{i + 1}]"]] = out.friction_torque[i]
        values[vr["I_jaw"]] = self._measured(out.current_jaw)
        values[vr["F_g_true"]] = out.squeeze_force
        values[vr["x_jaw"]] = out.jaw_position

    def _publish_state(self):
        """:meth:`_publish` of the plant's current outputs, read from its state (no PlantOutputs built)."""
        values, plant = self.values, self.plant
        noisy = self.noise > 0.0
        measured = self._measured
        for (q, qd, current, voltage, load, friction), axis, v, tau in zip(
                self._joint_vrs, plant.joints, plant.voltage, plant.load_torque):
            values[q] = axis.angle
            values[qd] = axis.speed
            values[current] = measured(axis.current) if noisy else axis.current
            values[voltage] = v
            values[load] = tau
            values[friction] = axis.friction_torque
        jaw = plant.jaw
        current_jaw, squeeze, position = self._jaw_vrs
        values[current_jaw] = measured(jaw.current) if noisy else jaw.current
        values[squeeze] = plant.contact_force()
        values[position] = jaw.angle / plant.G

    def internal_state(self):
        settings = (self.plant, getattr(self, "q_start", None), getattr(self, "q_end", None),
                    getattr(self, "move", None), getattr(self, "squeeze_ref", None),
                    getattr(self, "noise", 0.0), getattr(self, "rng", None))
        return {"pickle": base64.b64encode(pickle.dumps(settings)).decode("ascii")}

    def restore_internal_state(self, state):
        self.plant, self.q_start, self.q_end, self.move, self.squeeze_ref, self.noise, self.rng = pickle.loads(
            base64.b64decode(state["pickle"]))
        self._q_ref_cache = [None, None]
