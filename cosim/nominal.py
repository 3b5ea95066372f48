"""Estimator parameters that match the plant's nominal ones, read from the plant's design.

The design (``plant_design.json`` in the plant FMU's resources) is the single source: the
estimator gets the same k_t, r, eta, friction and link data the plant runs with, so any
remaining error comes from what the estimator does not model (Stribeck, stick history,
efficiency at rest, dynamics) or from a mismatch a scenario applies on purpose.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

PER_JOINT_MISMATCH = ("k_t", "r", "eta", "tau_c", "tau_s", "b")


def plant_design_from_fmu(plant_fmu: Path) -> dict:
    with zipfile.ZipFile(plant_fmu) as archive:
        return json.loads(archive.read("resources/plant_design.json"))


def matching_estimator_parameters(design: dict, self_weight: bool) -> dict[str, float]:
    """Estimator FMU parameter values (by variable name) equal to the plant's nominal ones."""
    values: dict[str, float] = {}
    for i, joint in enumerate(design["joints"], start=1):
        values[f"k_t[{i}]"] = joint["k_t"]
        values[f"r[{i}]"] = joint["r"]
        values[f"eta[{i}]"] = joint["eta"]
        values[f"tau_c[{i}]"] = joint["tau_c"]
        values[f"tau_s[{i}]"] = joint["tau_s"] + joint["b_eq"] * joint["v_stick"]
        values[f"b[{i}]"] = joint["b_eq"]
    arm = design["arm"]
    for i, length in enumerate(arm["link_lengths"], start=1):
        values[f"l[{i}]"] = length
        values[f"m_link[{i}]"] = arm["link_masses"][i - 1] if self_weight else 0.0
        values[f"V_link[{i}]"] = arm["link_volumes"][i - 1] if self_weight else 0.0
    values["rho_water"] = arm["rho_water"]
    jaw = design["jaw"]
    values.update({"k_t_jaw": jaw["k_t"], "r_jaw": jaw["r"], "eta_jaw": jaw["eta"], "G_jaw": jaw["G"],
                   "tau_c_jaw": jaw["tau_c"]})
    values["qd_standstill"] = max(joint["v_stick"] for joint in design["joints"]) * 10.0
    return values


def apply_mismatch(values: dict[str, float], factors: dict[str, float]) -> dict[str, float]:
    """Scale per-joint estimator parameters, e.g. {"k_t": 1.1, "tau_c": 0.8} (all joints)."""
    unknown = set(factors) - set(PER_JOINT_MISMATCH)
    if unknown:
        raise KeyError(f"mismatch factors for {sorted(unknown)}: only {PER_JOINT_MISMATCH} can be scaled")
    scaled = dict(values)
    for base, factor in factors.items():
        for name in values:
            if name.startswith(f"{base}["):
                scaled[name] = values[name] * factor
    return scaled
