"""The FMUs this project builds, by model identifier."""

from __future__ import annotations

from pathlib import Path

from gripforce.estimator_variables import SIGN_CONVENTION, estimator_variables
from models.load_variables import PROFILE_CODES, load_variables

from .builder import FMU_SRC, FmuSpec

PLANT_STEP = 1e-3
"""Internal step of the plant FMU [s]; its communication step must be a multiple of it."""


def _plant_design_json() -> tuple[str, dict]:
    import json

    from models.design import plant_design
    from models.parameters import bravo_defaults

    design = plant_design(bravo_defaults(), dt=PLANT_STEP)
    return json.dumps(design, allow_nan=True), design["analysis"]


def _plant_intro(analysis: dict) -> list[str]:
    joints = analysis["joints"]
    bandwidths = ", ".join(f"{j['bandwidth']:.1f}" for j in joints) if joints and \
        "bandwidth" in joints[0] else "see models/design.py"
    return [
        "Three Bravo-class joint drives (DC motor, gearbox r = 120 with direction-dependent efficiency, "
        "Coulomb + viscous + Stribeck friction with stick at standstill) under cascaded P-position / "
        "PI-velocity control, the jaw drive under squeeze-force control, and the arm statics "
        "tau = J^T F + tau_g (weight minus buoyancy of the links when self_weight is true).",
        f"Designed and discretised (ZOH) with python-control at build time; internal step {PLANT_STEP} s, "
        "so the communication step must be a multiple of it. Position-loop bandwidths [rad/s]: "
        f"{bandwidths}.",
        "Input F: the wrench the end-effector exerts on the environment (same convention as "
        "GripForceEstimator). The plant starts at rest in static equilibrium with the initial F.",
    ]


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
                "[-tau_s, +tau_s] and its resting gear passes any torque between eta r tau_m and r tau_m / eta, "
                "so the load is reported as a point estimate W and an interval [W_min, W_max] over that box. "
                "The point estimate uses tau_f = 0 at standstill (the paper), or with friction_memory the "
                "Coulomb friction of each joint's last motion.",
                "Near a singular pose the pseudoinverse is damped (damped least squares) and status has bit 1 "
                "set. Bad input gives fmi2Discard, a log message naming the variable, held outputs and a "
                "status flag.",
                "Target machine: the Python the FMU was built for (see resources/REQUIREMENTS.txt).",
                "On Linux x86-64 the equations run as C (resources/gripforce_kernels_linux64.so, translated at "
                "build time from the traced Python and bit-identical to it); elsewhere in Python.",
            ],
            table=estimator_variables(),
            resource_builder=_estimator_kernels,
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
        "GripForcePlant": _plant_spec(),
    }


def _estimator_kernels(folder: Path) -> list[Path]:
    """C translations of the traced estimate of every parameter structure (gripforce.native_kernel)."""
    from gripforce.estimator_variables import structure_examples, traced_estimate

    from .c_kernels import build_kernels

    return build_kernels([traced_estimate(values) for values in structure_examples()], folder)


def _plant_spec() -> FmuSpec:
    from models.plant_variables import plant_variables

    design_json, analysis = _plant_design_json()
    return FmuSpec(
        script=FMU_SRC / "grip_force_plant_fmu.py",
        title="GripForcePlant: Bravo-class manipulator drive trains with controllers",
        intro=_plant_intro(analysis),
        table=plant_variables(),
        ships_models=True,
        extra_resources={"plant_design.json": design_json},
    )
