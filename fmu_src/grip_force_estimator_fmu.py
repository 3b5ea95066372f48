"""FMU adapter: GripForceEstimator, the paper's grip-force estimator as FMI 2.0 Co-Simulation.

The equations live in ``gripforce.estimator``; the interface in
``gripforce.estimator_variables``. This adapter only moves values between the two, checks
them, and turns bad input into fmi2Discard with a log message instead of an exception.

Steps run ``estimator.compile_estimate``: the estimator's equations, traced once per parameter
structure into straight-line code that gives bit for bit what ``estimator.estimate`` gives (the
parameter values and the arm geometry are its arguments, so changing a tunable costs nothing),
through its C translation shipped in resources/ where there is one (``gripforce.native_kernel``,
the same bits again), else in Python.
"""

import gripforce
from gripforce import arm_config, estimator, native_kernel, status
from gripforce.estimator_variables import (SIGN_CONVENTION, arm_geometry, estimator_parameters, estimator_variables,
                                           traced_estimate)
from gripforce.fmi_slave import TabledSlave

N = arm_config.N_JOINTS


class GripForceEstimator(TabledSlave):
    author = "gripforce contributors"
    license = "MIT"
    version = gripforce.__version__
    description = ("Grip-force estimator for an ROV manipulator from motor currents (planar 3R, "
                   f"Jacobian-transpose statics). Sign convention: {SIGN_CONVENTION}.")
    table = estimator_variables()

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        vr = self.vr
        self.input_vrs = ([vr[f"q[{i + 1}]"] for i in range(N)], [vr[f"qd[{i + 1}]"] for i in range(N)],
                          [vr[f"I[{i + 1}]"] for i in range(N)], vr["I_jaw"])
        self.output_vrs = [(v.name, vr[v.name]) for v in self.table if v.causality == "output"]
        self.status_vr = vr["status"]
        # Hot path: the inputs by one itemgetter, the outputs by one slice. (Imported here, not at the
        # top: pythonfmu recompiles and re-runs this script at every instantiation and inspects every
        # class it defines or imports, so the script is kept lean.)
        from operator import itemgetter

        self._get_inputs = itemgetter(*self.input_vrs[0], *self.input_vrs[1], *self.input_vrs[2], vr["I_jaw"])
        output_refs = [ref for _, ref in self.output_vrs]
        self._output_slice = (slice(output_refs[0], output_refs[-1] + 1)
                              if output_refs == list(range(output_refs[0], output_refs[-1] + 1)) else None)
        self._output_names = tuple(name for name, _ in self.output_vrs)
        self._status_index = self._output_names.index("status")
        self.compiled = None
        self.kernel_in_use = None
        self.parameter_vector = None
        self.geometry = None
        self.params = None
        self.arm = None
        self.problems_reported = ()
        self.last_currents = [None] * (N + 1)
        self.unchanged_steps = [0] * (N + 1)
        self.last_step_size = None
        self.last_direction = [0.0] * N

    def exit_initialization_mode(self):
        self._refresh_parameters()
        self._estimate(step_size=None)

    def do_step(self, current_time, step_size):
        if self.parameters_changed:
            self._refresh_parameters()
        return self._estimate(step_size)

    def _refresh_parameters(self):
        self.parameters_changed = False
        problems = self.parameter_problems()
        values = self.named_values("parameter")
        if not problems:
            problems = [f"parameter tau_s[{i}] = {values[f'tau_s[{i}]']!r}: below tau_c[{i}] = "
                        f"{values[f'tau_c[{i}]']!r}" for i in range(1, N + 1)
                        if values[f"tau_s[{i}]"] < values[f"tau_c[{i}]"]]
        if problems:
            self.params = None
            self._report(problems)
            return
        self.params = estimator_parameters(values)
        self.arm = arm_config.make_arm(values)
        try:
            self.compiled, kernel = native_kernel.accelerated(traced_estimate(values), self.resources)
        except Exception as error:  # never fatal: step the reference implementation instead
            self.log_warning(f"{self.instance_name}: tracing the estimator failed ({error!r})")
            self.compiled, kernel = self._uncompiled, "reference implementation (tracing failed)"
        if kernel != self.kernel_in_use:
            self.log(f"{self.instance_name}: steps with the {kernel}")
            self.kernel_in_use = kernel
        self.parameter_vector = self.params.vector()
        self.geometry = tuple(values[name] for name in arm_geometry()[1])
        self.qd_max = values["qd_max"]
        self.freeze_steps = values["freeze_steps"]

    def _report(self, problems):
        if tuple(problems) != self.problems_reported:
            for problem in problems:
                self.log_error(f"{self.instance_name}: {problem}")
            self.problems_reported = tuple(problems)

    def _hold(self, flag):
        """Keep the last valid outputs; only the status says why."""
        self.values[self.status_vr] = flag
        return False

    def _estimate(self, step_size):
        if self.params is None:
            for name, vr in self.output_vrs:
                self.values[vr] = self.table[vr].start
            return self._hold(status.INVALID_PARAMETER)
        values = self.values
        inputs = self._get_inputs(values)
        q, qd, currents, current_jaw = inputs[:N], inputs[N:2 * N], inputs[2 * N:3 * N], inputs[3 * N]
        problems = estimator.input_problems(q, qd, currents, current_jaw, self.params, self.qd_max)
        if problems:
            self._report([f"input {name} = {value!r}: {reason}" for name, value, reason in problems])
            return self._hold(status.INVALID_INPUT)
        self.problems_reported = ()

        outputs = self.compiled(q, qd, currents, current_jaw, self.parameter_vector, self.last_direction,
                                self.geometry)
        if self.params.friction_memory:
            standstill = self.params.qd_standstill
            self.last_direction = [estimator.last_motion_direction(d, v, standstill)
                                   for d, v in zip(self.last_direction, qd)]
        if self._output_slice is not None:
            values[self._output_slice] = outputs
        else:
            for (_, vr), value in zip(self.output_vrs, outputs):
                values[vr] = value
        values[self.status_vr] = outputs[self._status_index] | self._sensor_flags(inputs[2 * N:], step_size)
        return True

    def _uncompiled(self, q, qd, current, current_jaw, parameters, last_direction, geometry):
        result = estimator.estimate(q, qd, current, current_jaw, self.params, self.arm, last_direction=last_direction)
        return tuple(result[name] for name in self._output_names)

    def _sensor_flags(self, currents, step_size):
        flags = 0
        unchanged = self.unchanged_steps
        for k, (now, before) in enumerate(zip(currents, self.last_currents)):
            unchanged[k] = unchanged[k] + 1 if now == before else 0
        self.last_currents = currents
        if 0 < self.freeze_steps <= max(unchanged):
            flags |= status.SENSOR_FROZEN
        if step_size is not None:
            if self.last_step_size is not None and status.step_size_changed(self.last_step_size, step_size):
                flags |= status.STEP_SIZE_CHANGED
            self.last_step_size = step_size
        return flags

    def internal_state(self):
        return {"last_currents": list(self.last_currents), "unchanged_steps": list(self.unchanged_steps),
                "last_step_size": self.last_step_size, "problems_reported": list(self.problems_reported),
                "last_direction": list(self.last_direction)}

    def restore_internal_state(self, state):
        self.last_currents = list(state["last_currents"])
        self.unchanged_steps = list(state["unchanged_steps"])
        self.last_step_size = state["last_step_size"]
        self.last_direction = list(state["last_direction"])
        self.problems_reported = tuple(state["problems_reported"])
        self.parameters_changed = True
