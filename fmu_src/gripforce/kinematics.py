"""Arm kinematics behind a small interface: joint count, task Jacobian, gravity torques.

Frame: the arm moves in a vertical plane, x horizontal, y up, gravity along -y (paper Fig. 1).
Joint angles are relative (q_i measured from link i-1), positive counter-clockwise.

The estimator only needs :class:`Kinematics`; any arm (n joints, spatial, from DH tables or
URDF) that provides it can replace :class:`PlanarSerialArm` without touching the FMU adapter.
Every function works on floats and, element-wise, on equally shaped numpy arrays, given the
matching ``Backend`` (see ``backend``).
"""

from __future__ import annotations

from typing import Protocol, Sequence

from .backend import Backend, SCALAR

GRAVITY = 9.80665
"""Standard gravity g [m/s2]."""


class Kinematics(Protocol):
    """What the estimator needs from an arm."""

    n_joints: int
    """Number of actuated joints n [1]."""

    task_names: tuple[str, ...]
    """Names of the task-space rows of :meth:`jacobian`, forces first (e.g. F_x, F_y, M_z)."""

    n_force_rows: int
    """How many leading task rows are forces [N] (the rest are moments [N.m])."""

    def jacobian(self, q: Sequence, xp: Backend = SCALAR) -> list[list]:
        """Task Jacobian J(q), rows = task coordinates, columns = joints (Eq. 25, Eq. 4)."""

    def gravity_torque(self, q: Sequence, link_net_weights: Sequence, xp: Backend = SCALAR) -> list:
        """Joint torques [N.m] the actuators must supply to hold the links' net weights [N]."""


class PlanarSerialArm:
    """Planar nR arm with revolute joints in the vertical plane (Eqs. 23-25 for n = 3).

    Task rows: x [m], y [m] and tool angle phi = q_1 + ... + q_n [rad]. With the Jacobian
    transpose these rows carry the wrench components F_x [N], F_y [N] and M_z [N.m] (Eq. 5).
    """

    task_names = ("F_x", "F_y", "M_z")
    n_force_rows = 2

    def __init__(self, link_lengths: Sequence[float]):
        if len(link_lengths) < 1:
            raise ValueError("a planar arm needs at least one link")
        self.link_lengths = tuple(link_lengths)
        """l_i [m]: numbers, or traced values when ``estimator.compile_estimate`` traces the geometry."""
        self.n_joints = len(self.link_lengths)

    def absolute_angles(self, q: Sequence) -> list:
        """Absolute link angles theta_i = q_1 + ... + q_i [rad]."""
        angles, total = [], 0.0
        for qi in q:
            total = total + qi
            angles.append(total)
        return angles

    def forward(self, q: Sequence, xp: Backend = SCALAR) -> tuple:
        """End-effector position x, y [m] (Eqs. 23, 24) and tool angle phi [rad]."""
        angles = self.absolute_angles(q)
        x = sum(length * xp.cos(a) for length, a in zip(self.link_lengths, angles))
        y = sum(length * xp.sin(a) for length, a in zip(self.link_lengths, angles))
        return x, y, angles[-1]

    def jacobian(self, q: Sequence, xp: Backend = SCALAR) -> list[list]:
        """3 x n Jacobian of (x, y, phi); rows 1-2 are the paper's Eq. (25)."""
        angles = self.absolute_angles(q)
        dx = [-length * xp.sin(a) for length, a in zip(self.link_lengths, angles)]
        dy = [length * xp.cos(a) for length, a in zip(self.link_lengths, angles)]
        row_x = [sum(dx[i:]) for i in range(self.n_joints)]
        row_y = [sum(dy[i:]) for i in range(self.n_joints)]
        row_phi = [1.0] * self.n_joints
        return [row_x, row_y, row_phi]

    def gravity_torque(self, q: Sequence, link_net_weights: Sequence, xp: Backend = SCALAR) -> list:
        """tau_g,k = sum_{i>=k} w_i (x_ci - x_{k-1}) with link centres at mid-link [N.m].

        ``link_net_weights`` w_i [N] are weight minus buoyancy, (m_i - rho V_i) g; the result is
        the torque the joints must supply to hold the arm still (positive w, link pointing
        along +x: positive torque).
        """
        angles = self.absolute_angles(q)
        cos = [xp.cos(a) for a in angles]
        joint_x = [0.0]
        for length, c in zip(self.link_lengths, cos):
            joint_x.append(joint_x[-1] + length * c)
        centre_x = [joint_x[i] + 0.5 * self.link_lengths[i] * cos[i] for i in range(self.n_joints)]
        return [
            sum(link_net_weights[i] * (centre_x[i] - joint_x[k]) for i in range(k, self.n_joints))
            for k in range(self.n_joints)
        ]


def link_net_weights(masses: Sequence[float], volumes: Sequence[float], rho_water: float) -> list[float]:
    """Net weight of each link in water, (m_i - rho V_i) g [N] (weight minus buoyancy)."""
    return [(m - rho_water * v) * GRAVITY for m, v in zip(masses, volumes)]
