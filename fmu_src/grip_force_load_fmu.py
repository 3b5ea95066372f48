"""FMU adapter: GripForceLoad, the true load on the gripper over time (the scenario's ground truth).

Profiles and their formulas live in ``models.loads`` (shipped as ``gripforce_models``).
"""

import gripforce
from gripforce.fmi_slave import TabledSlave
from gripforce_models.load_variables import load_variables, make_profile, slip_onset



class GripForceLoad(TabledSlave):
    author = "gripforce contributors"
    license = "MIT"
    version = gripforce.__version__
    description = ("True load profiles at the gripper (static, detach pull, lift through water with Morison "
                   "loads, grip slip). Output F: the wrench the end-effector exerts on the environment.")
    table = load_variables()

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.profile = None
        self.onset = float("inf")
        self.time = 0.0
        self.outputs = [self.vr[n] for n in ("F_x", "F_y", "M_z", "W_true")]
        self.slipping_vr = self.vr["slipping"]

    def setup_experiment(self, start_time, stop_time, tolerance):
        self.time = start_time

    def get_real(self, vrs):
        """Outputs follow the parameters at once, also in initialization mode (for masters that
        propagate initial values, such as libcosim)."""
        if self.parameters_changed:
            self._evaluate(self.time)
        values = self.values  # TabledSlave.get_real without float(): pythonfmu's PyFloat_AsDouble
        return [values[vr] for vr in vrs]  # gives the same double for every number held here

    def exit_initialization_mode(self):
        self._evaluate(self.time)

    def do_step(self, current_time, step_size):
        self.time = time = current_time + step_size
        profile = self.profile
        if self.parameters_changed or profile is None:
            return self._evaluate(time)
        sample = profile(time)  # _evaluate(time) with the profile up to date, written out
        values = self.values
        fx, fy, mz, w_true = self.outputs
        values[fx], values[fy], values[mz], values[w_true] = sample.fx, sample.fy, sample.mz, sample.w_true
        values[self.slipping_vr] = time >= self.onset
        return True

    def _evaluate(self, time):
        if self.parameters_changed:
            self.parameters_changed = False
            problems = self.parameter_problems()
            try:
                self.profile = None if problems else make_profile(self.named_values("parameter"))
            except (ValueError, TypeError) as error:
                problems = [f"load profile parameters rejected: {error}"]
            if problems:
                for problem in problems:
                    self.log_error(f"{self.instance_name}: {problem}")
                self.profile = None
            else:
                self.onset = slip_onset(self.profile)
        if self.profile is None:
            return False
        sample = self.profile(time)
        for vr, value in zip(self.outputs, (sample.fx, sample.fy, sample.mz, sample.w_true)):
            self.values[vr] = value
        self.values[self.slipping_vr] = time >= self.onset
        return True
