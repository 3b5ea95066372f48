"""Variable table of the GripForceLoad FMU, generated from the load-profile dataclasses.

Each profile's fields become parameters ``<profile>.<field>`` (defaults, descriptions and
units from the dataclass); the Integer parameter ``profile`` selects which one runs.
Stdlib only: shipped inside the FMU.
"""

from __future__ import annotations

import dataclasses

from gripforce.field_docs import field_docs
from gripforce.fmi_variables import Variable

from .loads import LOAD_PROFILES

PROFILE_CODES = {code: name for code, name in enumerate(LOAD_PROFILES, start=1)}
"""Value of the ``profile`` parameter -> registry name of the load profile."""


def _build_table() -> tuple[Variable, ...]:
    """The table, from the profiles' source (field docstrings).

    Built once, when this module is imported: a host may delete the folder the module came from
    after the first instantiation (FMPy and libcosim remove their extraction folders), and the
    module may have been imported by another FMU of the process that never asked for the table.
    pythonfmu re-imports the FMU script at every instantiation, where a failing import crashes
    the host."""
    listing = ", ".join(f"{code} = {name}" for code, name in PROFILE_CODES.items())
    table = [Variable("profile", "parameter", "Integer", f"Load profile: {listing}", 1,
                      min=1, max=len(PROFILE_CODES))]
    for name, cls in LOAD_PROFILES.items():
        docs = field_docs(cls)
        for f in dataclasses.fields(cls):
            description, unit = docs[f.name]
            table.append(Variable(f"{name}.{f.name}", "parameter", "Real", f"{name}: {description}",
                                  float(f.default), unit=unit))
    wrench = "true wrench the end-effector exerts on the environment (tau = J^T F + tau_g)"
    table += [
        Variable("F_x", "output", "Real", f"F_x of the {wrench}", 0.0, unit="N", group="force"),
        Variable("F_y", "output", "Real", f"F_y of the {wrench}", 0.0, unit="N", group="force"),
        Variable("M_z", "output", "Real", f"M_z of the {wrench}", 0.0, unit="N.m", group="torque"),
        Variable("W_true", "output", "Real", "True load magnitude |(F_x, F_y)| (Eq. 12)", 0.0, unit="N",
                 group="force"),
        Variable("slipping", "output", "Boolean", "The sample slips or is lost (from the slip onset on)", False),
    ]
    return tuple(table)


_TABLE = _build_table()


def load_variables() -> list[Variable]:
    return list(_TABLE)


def make_profile(values: dict):
    """The selected profile, built from FMU parameter values keyed by variable name."""
    name = PROFILE_CODES[values["profile"]]
    cls = LOAD_PROFILES[name]
    return cls(**{f.name: values[f"{name}.{f.name}"] for f in dataclasses.fields(cls)})


def slip_onset(profile) -> float:
    """When the profile's sample starts to slip [s]; inf for profiles that never slip."""
    onset = getattr(profile, "slip_onset_time", None)
    return onset() if onset is not None else float("inf")
