"""The FMUs this project builds, by model identifier."""

from __future__ import annotations

from gripforce.estimator_variables import SIGN_CONVENTION, estimator_variables
from models.load_variables import PROFILE_CODES, load_variables

from .builder import FMU_SRC, FmuSpec


def fmu_specs() -> dict[str, FmuSpec]:
    return {
        "GripForceEstimator": FmuSpec(
            script=FMU_SRC / "grip_force_estimator_fmu.py",
            title="GripForceEstimator: grip-force estimation from ROV manipulator motor currents",
            intro=[
                "Estimates the external load W at the gripper and the required grip force from joint motor "
                "currents (Eqs. 7-22 of the paper), and the squeeze force from the jaw motor current.",
                f"Sign convention: {SIGN_CONVENTION}. The currents giving the paper's Eq. (30) torques "
                "(-50.25, -32.93, -15.54) N.m at q = (30, -45, 20) deg return F = (0, -100) N.",
                "Observability: the squeeze of the two fingers is an internal force and cancels in the wrench "
                "the arm carries, so arm joint torques reveal the external load, not the squeeze; F_g comes "
                "from the jaw actuator. At standstill each joint may hold any friction torque in "
                "[-tau_s, +tau_s], so the load is reported as a point estimate W and an interval "
                "[W_min, W_max].",
                "Near a singular pose the pseudoinverse is damped (damped least squares) and status has bit 1 "
                "set. Bad input gives fmi2Discard, a log message naming the variable, held outputs and a "
                "status flag.",
                "Target machine: the Python the FMU was built for (see resources/REQUIREMENTS.txt).",
            ],
            table=estimator_variables(),
        ),
        "GripForceLoad": FmuSpec(
            script=FMU_SRC / "grip_force_load_fmu.py",
            title="GripForceLoad: true load profiles at the gripper",
            intro=[
                "The ground truth of a scenario: the wrench the end-effector exerts on the environment "
                "(same sign convention as GripForceEstimator) and the true load W_true = |(F_x, F_y)|.",
                "Profiles (parameter profile): " + ", ".join(f"{c} = {n}" for c, n in PROFILE_CODES.items())
                + ". Their formulas are in models/loads.py (Morison drag and added mass for the lift).",
                "Outputs after a step are the values at the end of that step.",
            ],
            table=load_variables(),
            ships_models=True,
        ),
    }
