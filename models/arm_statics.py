"""Arm statics for the plant: true wrench and own weight -> joint load torques. Stdlib only.

Sign convention (project-wide): F = (F_x, F_y, M_z) is the wrench the end-effector exerts on
the environment [N, N, N.m]. The torque the actuators must supply to hold the arm still is

    tau_load = J(q)^T F + tau_g(q)          (Eq. 5 plus own weight minus buoyancy)

with J the 3 x n task Jacobian of ``gripforce.kinematics`` (rows x, y, phi) and tau_g the
gravity torque of the links' net weights (m_i - rho V_i) g at mid-link.
"""

from __future__ import annotations

import math
from typing import Sequence

from gripforce.kinematics import PlanarSerialArm, link_net_weights


def jacobian_transpose_torque(jacobian: Sequence[Sequence[float]], wrench: Sequence[float]) -> list[float]:
    """tau = J^T F [N.m] (Eq. 5, Eq. 27) for a 3 x n Jacobian and F = (F_x, F_y, M_z)."""
    n = len(jacobian[0])
    return [sum(jacobian[row][j] * wrench[row] for row in range(len(wrench))) for j in range(n)]


class ArmStatics:
    """Load torques of the planar arm for the plant (true values, no estimation)."""

    def __init__(self, link_lengths: Sequence[float], link_masses: Sequence[float],
                 link_volumes: Sequence[float], rho_water: float):
        self.kinematics = PlanarSerialArm(link_lengths)
        self.n_joints = self.kinematics.n_joints
        self.net_weights = link_net_weights(link_masses, link_volumes, rho_water)
        """(m_i - rho V_i) g [N] of each link."""

    def gravity_torque(self, q: Sequence[float]) -> list[float]:
        """tau_g(q) [N.m]: joint torques that hold the links' own net weight."""
        return self.kinematics.gravity_torque(q, self.net_weights)

    def load_torque(self, q: Sequence[float], wrench: Sequence[float]) -> list[float]:
        """tau_load = J(q)^T F + tau_g(q) [N.m], F = (F_x [N], F_y [N], M_z [N.m])."""
        external = jacobian_transpose_torque(self.kinematics.jacobian(q), wrench)
        gravity = self.gravity_torque(q)
        return [e + g for e, g in zip(external, gravity)]


def link_inertia_about_joints(link_lengths: Sequence[float], link_masses: Sequence[float],
                              q: Sequence[float]) -> list[float]:
    """Inertia [kg.m2] about joint k of links k..n (uniform slender rods) at pose q [rad].

    J_k = sum_{i>=k} (m_i l_i^2 / 12 + m_i |c_i - p_k|^2), c_i the mid-link centre, p_k joint k.
    Used once, at a reference pose, as the constant joint-side load inertia of the decoupled
    drive model (the configuration dependence and cross-coupling of M(q) are neglected: the
    test bench is quasi-static, paper hypothesis 1).
    """
    angle, joints = 0.0, [(0.0, 0.0)]
    for length, qi in zip(link_lengths, q):
        angle += qi
        x, y = joints[-1]
        joints.append((x + length * math.cos(angle), y + length * math.sin(angle)))
    centres = [((joints[i][0] + joints[i + 1][0]) / 2.0, (joints[i][1] + joints[i + 1][1]) / 2.0)
               for i in range(len(link_lengths))]
    n = len(link_lengths)
    return [
        sum(link_masses[i] * link_lengths[i] ** 2 / 12.0
            + link_masses[i] * ((centres[i][0] - joints[k][0]) ** 2 + (centres[i][1] - joints[k][1]) ** 2)
            for i in range(k, n))
        for k in range(n)
    ]
