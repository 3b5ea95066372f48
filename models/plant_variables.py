"""Variable table of the GripForcePlant FMU and its joint-setpoint trajectory. Stdlib only."""

from __future__ import annotations

import math

from gripforce.fmi_variables import Variable, indexed

from .parameters import PAPER_POSE_DEG

N = 3
PAPER_POSE = tuple(math.radians(a) for a in PAPER_POSE_DEG)


def plant_variables() -> list[Variable]:
    wrench = "true wrench the end-effector exerts on the environment"
    real = dict(type="Real")
    return [
        Variable("F_x", "input", "Real", f"F_x of the {wrench}", 0.0, unit="N", group="force"),
        Variable("F_y", "input", "Real", f"F_y of the {wrench}", 0.0, unit="N", group="force"),
        Variable("M_z", "input", "Real", f"M_z of the {wrench}", 0.0, unit="N.m", group="torque"),
        *indexed("q_start", N, causality="parameter", unit="rad", start=PAPER_POSE, min=-10.0, max=10.0, **real,
                 description="Joint {i} angle at the start, held until t_move_start (paper pose)"),
        *indexed("q_end", N, causality="parameter", unit="rad", start=PAPER_POSE, min=-10.0, max=10.0, **real,
                 description="Joint {i} angle at the end of the move"),
        Variable("t_move_start", "parameter", "Real", "Start of the joint move (half-cosine profile)", 1.0,
                 unit="s", min=0.0),
        Variable("t_move_duration", "parameter", "Real", "Duration of the joint move", 2.0, unit="s",
                 min=1e-6),
        Variable("squeeze_ref", "parameter", "Real", "Jaw squeeze-force setpoint (0: jaw open)", 250.0,
                 unit="N", min=0.0, max=2000.0),
        Variable("self_weight", "parameter", "Boolean",
                 "Include the links' weight minus buoyancy in the joint loads (false: the paper's case)", True),
        Variable("friction", "parameter", "Boolean",
                 "Joint and jaw friction (stick, Coulomb, Stribeck, viscous); false: linear drives", True),
        Variable("directional_efficiency", "parameter", "Boolean",
                 "Gear efficiency by power flow (motoring eta, back-driven 1/eta); false: eta always", True),
        Variable("current_noise", "parameter", "Real",
                 "Standard deviation of white noise added to the measured motor and jaw currents (0: none)",
                 0.0, unit="A", min=0.0, max=10.0),
        Variable("noise_seed", "parameter", "Integer", "Seed of the current-noise generator (deterministic)", 1,
                 min=0, max=2_147_483_647),
        *indexed("q", N, causality="output", unit="rad", start=0.0, group="angular_displacement", **real,
                 description="Joint {i} angle"),
        *indexed("qd", N, causality="output", unit="rad/s", start=0.0, group="angular_velocity", **real,
                 description="Joint {i} angular velocity"),
        *indexed("I", N, causality="output", unit="A", start=0.0, group="current", **real,
                 description="Motor {i} current as measured (true current plus current_noise)"),
        Variable("I_jaw", "output", "Real", "Jaw motor current as measured (plus current_noise)", 0.0, unit="A",
                 group="current"),
        *indexed("V", N, causality="output", unit="V", start=0.0, group="voltage", **real,
                 description="Motor {i} voltage over the last step"),
        *indexed("tau_load", N, causality="output", unit="N.m", start=0.0, group="torque", **real,
                 description="True load torque at joint {i}, J^T F + tau_g"),
        *indexed("tau_f", N, causality="output", unit="N.m", start=0.0, group="torque", **real,
                 description="True friction torque at joint {i} (held torque while stuck)"),
        Variable("F_g_true", "output", "Real", "True squeeze force of the jaw on the sample", 0.0, unit="N",
                 group="force"),
        Variable("x_jaw", "output", "Real", "Jaw closure", 0.0, unit="m", group="length"),
    ]


def setpoint(t: float, q_start, q_end, t_start: float, duration: float) -> list[float]:
    """Half-cosine joint move [rad]: q_start until t_start, q_end after t_start + duration."""
    s = min(max((t - t_start) / duration, 0.0), 1.0)
    blend = 0.5 * (1.0 - math.cos(math.pi * s))
    return [a + (b - a) * blend for a, b in zip(q_start, q_end)]
