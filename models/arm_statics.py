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

from gripforce.backend import SCALAR
from gripforce.kinematics import PlanarSerialArm, link_net_weights


def jacobian_transpose_torque(jacobian: Sequence[Sequence[float]], wrench: Sequence[float]) -> list[float]:
    """tau = J^T F [N.m] (Eq. 5, Eq. 27) for a 3 x n Jacobian and F = (F_x, F_y, M_z)."""
    n = len(jacobian[0])
    return [sum(jacobian[row][j] * wrench[row] for row in range(len(wrench))) for j in range(n)]


def _same(a: float, b: float) -> bool:
    """a and b are one object, or Python floats equal bit for bit (NaN never is; -0.0 is not 0.0)."""
    return a is b or (type(a) is float and type(b) is float and a == b
                      and (a != 0.0 or math.copysign(1.0, a) == math.copysign(1.0, b)))


class ArmStatics:
    """Load torques of the planar arm for the plant (true values, no estimation)."""

    def __init__(self, link_lengths: Sequence[float], link_masses: Sequence[float],
                 link_volumes: Sequence[float], rho_water: float):
        self.kinematics = PlanarSerialArm(link_lengths)
        self.n_joints = self.kinematics.n_joints
        self.net_weights = link_net_weights(link_masses, link_volumes, rho_water)
        """(m_i - rho V_i) g [N] of each link."""
        self._three_links = (type(self.kinematics) is PlanarSerialArm and self.n_joints == 3
                             and len(self.net_weights) == 3)
        """True: :meth:`load_torque` takes the written-out three-link path."""
        self._last: tuple | None = None
        """(q_1, q_2, q_3, F_x, F_y, M_z, torques) of the last three-link evaluation."""

    def gravity_torque(self, q: Sequence[float]) -> list[float]:
        """tau_g(q) [N.m]: joint torques that hold the links' own net weight."""
        return self.kinematics.gravity_torque(q, self.net_weights)

    def load_torque(self, q: Sequence[float], wrench: Sequence[float]) -> list[float]:
        """tau_load = J(q)^T F + tau_g(q) [N.m], F = (F_x [N], F_y [N], M_z [N.m])."""
        if self.__dict__.get("_three_links") and len(q) == 3 and len(wrench) == 3:
            return self._load_torque_3(q, wrench)
        external = jacobian_transpose_torque(self.kinematics.jacobian(q), wrench)
        gravity = self.gravity_torque(q)
        return [e + g for e, g in zip(external, gravity)]

    def _load_torque_3(self, q: Sequence[float], wrench: Sequence[float]) -> list[float]:
        """:meth:`load_torque` of the planar three-link arm, written out (run once per plant step).

        Operation for operation what ``PlanarSerialArm.jacobian``, ``PlanarSerialArm.gravity_torque``
        and :func:`jacobian_transpose_torque` compute, with every ``sum`` kept over the same
        terms in the same order (so also Python's own float summation), hence the same bits.
        """
        q1, q2, q3 = q
        f_x, f_y, m_z = wrench
        last = self._last
        if (last is not None and _same(q1, last[0]) and _same(q2, last[1]) and _same(q3, last[2])
                and _same(f_x, last[3]) and _same(f_y, last[4]) and _same(m_z, last[5])):
            return list(last[6])  # the same inputs, bit for bit (a joint at rest, a steady load)
        sin, cos = SCALAR.sin, SCALAR.cos
        l1, l2, l3 = self.kinematics.link_lengths
        w1, w2, w3 = self.net_weights
        a1 = 0.0 + q1
        a2 = a1 + q2
        a3 = a2 + q3
        c1, c2, c3 = cos(a1), cos(a2), cos(a3)
        dx1, dx2, dx3 = -l1 * sin(a1), -l2 * sin(a2), -l3 * sin(a3)
        dy1, dy2, dy3 = l1 * c1, l2 * c2, l3 * c3
        x_1 = 0.0 + l1 * c1  # joint positions x_0 = 0, x_1, x_2
        x_2 = x_1 + l2 * c2
        m1 = 0.0 + 0.5 * l1 * c1  # link centres
        m2 = x_1 + 0.5 * l2 * c2
        m3 = x_2 + 0.5 * l3 * c3
        torque = (
            sum((sum((dx1, dx2, dx3)) * f_x, sum((dy1, dy2, dy3)) * f_y, 1.0 * m_z))
            + sum((w1 * (m1 - 0.0), w2 * (m2 - 0.0), w3 * (m3 - 0.0))),
            sum((sum((dx2, dx3)) * f_x, sum((dy2, dy3)) * f_y, 1.0 * m_z))
            + sum((w2 * (m2 - x_1), w3 * (m3 - x_1))),
            sum((sum((dx3,)) * f_x, sum((dy3,)) * f_y, 1.0 * m_z))
            + sum((w3 * (m3 - x_2),)),
        )
        self._last = (q1, q2, q3, f_x, f_y, m_z, torque)
        return list(torque)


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
