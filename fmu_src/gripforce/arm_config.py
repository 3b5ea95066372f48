"""The arm this estimator build serves: the paper's planar 3R (Fig. 1, Eqs. 23-25).

To estimate for another arm, provide the same three names (joint count, its geometry
parameters, a factory returning a ``kinematics.Kinematics``); the FMU adapter is unchanged.
Any number of joints works as is; a spatial arm (6 task rows, 3 force components) also needs
``linalg`` beyond 3x3 and the load interval for a 3-D zonotope (``estimator.load_interval``
is planar).
"""

from __future__ import annotations

from .fmi_variables import Variable, gather, indexed
from .kinematics import Kinematics, PlanarSerialArm

N_JOINTS = 3
PAPER_LINK_LENGTHS = (0.20, 0.18, 0.156)
"""l_1, l_2, l_3 [m] of the paper's numeric case (text after Eq. 28)."""


def arm_parameters() -> list[Variable]:
    return indexed(
        "l", N_JOINTS, causality="parameter", type="Real", unit="m", min=1e-6, max=10.0,
        start=PAPER_LINK_LENGTHS, group="length",
        description="Length of link {i} (joint {i} axis to the next axis; the last to the grasp point)",
    )


def make_arm(values: dict) -> Kinematics:
    return PlanarSerialArm(gather(values, "l", N_JOINTS))
