"""The paper's numeric case (Eqs. 17-31) with the digits it prints.

Each value carries the tolerance its printed digits imply: half a unit of the last digit
(0.5025 -> +-0.00005; "approximately 167" -> +-0.5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Q_DEG = (30.0, -45.0, 20.0)
"""Joint angles of the paper's case [deg] (text after Eq. 28)."""
Q_RAD = tuple(math.radians(a) for a in Q_DEG)
LINK_LENGTHS = (0.20, 0.18, 0.156)
"""l_1, l_2, l_3 [m]."""
FORCE = (0.0, -100.0)
"""f = [0, -100]^T N, Eq. (26)."""
LOAD = 100.0
"""W = 100 N, Eq. (17)."""
GRIP_FORCE_MID_RANGE = 147.0
"""F_g = 147 N of Eq. (22) [N]."""


@dataclass(frozen=True)
class Printed:
    equation: str
    quantity: str
    value: float
    tolerance: float
    unit: str


PRINTED = {
    "J_y1": Printed("(29)", "J_y,1", 0.5025, 0.00005, "m"),
    "J_y2": Printed("(29)", "J_y,2", 0.3293, 0.00005, "m"),
    "J_y3": Printed("(29)", "J_y,3", 0.1554, 0.00005, "m"),
    "tau1": Printed("(30)", "tau_1", -50.25, 0.005, "N.m"),
    "tau2": Printed("(30)", "tau_2", -32.93, 0.005, "N.m"),
    "tau3": Printed("(30)", "tau_3", -15.54, 0.005, "N.m"),
    "F_x": Printed("(26)", "F_x from the Eq. (30) torques", 0.0, 0.5, "N"),
    "F_y": Printed("(26)", "F_y from the Eq. (30) torques", -100.0, 0.5, "N"),
    "W": Printed("(17)", "W from the Eq. (30) torques", 100.0, 0.5, "N"),
    "F_g_mu_product": Printed("(19)", "F_g,min * mu = W (mu = 0.5 and 0.6)", 100.0, 0.5, "N"),
    "F_g_min_mu05": Printed("(20)", "F_g,min at mu = 0.5", 200.0, 0.5, "N"),
    "F_g_min_mu06": Printed("(21)", "F_g,min at mu = 0.6", 167.0, 0.5, "N"),
    "mu_min": Printed("(22)", "mu_min = W / F_g at F_g = 147 N", 0.68, 0.005, "1"),
    "M_wrist": Printed("(31)", "M = W l_3 (wrist moment balance)", 15.6, 0.05, "N.m"),
}
