"""Plant friction: Coulomb + Stribeck while sliding, stick up to tau_s at standstill. Stdlib only.

This is deliberately richer than the estimator's Eq. (10) model (tau_c sign(qd) + b qd): the
plant has a break-away torque tau_s >= tau_c, a Stribeck dip between them and a true stick
state, so the estimator is tested against a plant it does not match exactly. The viscous part
b_v w is linear and lives in the drive's state-space model, not here.
"""

from __future__ import annotations

import math


def sliding_friction(speed: float, direction: float, tau_c: float, tau_s: float, v_s: float,
                     delta: float) -> float:
    """Coulomb + Stribeck friction torque [N.m] opposing motion (viscous part excluded).

    tau = direction (tau_c + (tau_s - tau_c) exp(-(|w| / v_s)^delta)), w = ``speed`` [rad/s];
    ``direction`` (+1 / -1) is the sign of the motion, given explicitly because the joint may
    be sliding off from w = 0 just after break-away.
    """
    return direction * (tau_c + (tau_s - tau_c) * math.exp(-((abs(speed) / v_s) ** delta)))


def breaks_away(net_torque: float, tau_s: float) -> bool:
    """True when the torque trying to move a stuck joint, |tau_net| [N.m], exceeds tau_s [N.m]."""
    return abs(net_torque) > tau_s
