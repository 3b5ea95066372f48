"""FMI variable tables: one row per variable, the single source of truth for each FMU.

A table drives the FMU's registration, its modelDescription.xml (units, min/max,
variability, InitialUnknowns), the README and documentation tables and the OSP-IS sidecars.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Union

Value = Union[float, int, bool]

UNITS: dict[str, dict[str, int]] = {
    "1": {},
    "m": {"m": 1},
    "m2": {"m": 2},
    "m3": {"m": 3},
    "1/m": {"m": -1},
    "s": {"s": 1},
    "kg": {"kg": 1},
    "kg/m3": {"kg": 1, "m": -3},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "A": {"A": 1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m/A": {"kg": 1, "m": 2, "s": -2, "A": -1},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "V": {"kg": 1, "m": 2, "s": -3, "A": -1},
    "ohm": {"kg": 1, "m": 2, "s": -3, "A": -2},
    "H": {"kg": 1, "m": 2, "s": -2, "A": -2},
    "kg.m2": {"kg": 1, "m": 2},
    "N/s": {"kg": 1, "m": 1, "s": -3},
    "N/m": {"kg": 1, "s": -2},
    "N.s/m": {"kg": 1, "s": -1},
    "deg": {"rad": 1, "factor": 0.017453292519943295},
}
"""Units used by this project's FMUs: SI base-unit exponents and an optional factor (FMI 2.0 <BaseUnit>)."""


@dataclass(frozen=True)
class Variable:
    """One FMI scalar variable.

    causality: "input", "parameter" or "output"; type: "Real", "Integer" or "Boolean";
    variability defaults to "fixed" for parameters, "continuous" for Real inputs/outputs and
    "discrete" otherwise. ``group`` names the OSP-IS variable group (force, torque, ...).
    """

    name: str
    causality: str
    type: str
    description: str
    start: Value
    unit: Optional[str] = None
    min: Optional[float] = None
    max: Optional[float] = None
    variability: Optional[str] = None
    group: Optional[str] = None

    def __post_init__(self):
        if self.causality not in ("input", "parameter", "output"):
            raise ValueError(f"{self.name}: unknown causality {self.causality!r}")
        if self.type not in ("Real", "Integer", "Boolean"):
            raise ValueError(f"{self.name}: unknown type {self.type!r}")
        if self.type == "Real" and self.unit not in UNITS:
            raise ValueError(f"{self.name}: Real variables need a unit from UNITS, got {self.unit!r}")
        if self.type != "Real" and self.unit is not None:
            raise ValueError(f"{self.name}: FMI 2.0 allows units on Real variables only")
        if not self.description:
            raise ValueError(f"{self.name}: every variable needs a description")

    @property
    def fmi_variability(self) -> str:
        if self.variability:
            return self.variability
        if self.causality == "parameter":
            return "fixed"
        return "continuous" if self.type == "Real" else "discrete"

    def out_of_range(self, value) -> Optional[str]:
        """Why ``value`` is not acceptable for this variable, or None."""
        if self.type == "Real":
            if value != value or value in (float("inf"), float("-inf")):
                return "not finite"
        if self.min is not None and value < self.min:
            return f"below min = {self.min:g}"
        if self.max is not None and value > self.max:
            return f"above max = {self.max:g}"
        return None


def indexed(base: str, count: int, **fields) -> list[Variable]:
    """``base[1]`` ... ``base[count]``; a tuple ``start`` gives one start value per index."""
    start = fields.pop("start")
    description = fields.pop("description")
    return [
        Variable(
            name=f"{base}[{i + 1}]",
            start=start[i] if isinstance(start, (tuple, list)) else start,
            description=description.replace("{i}", str(i + 1)),
            **fields,
        )
        for i in range(count)
    ]


def units_used(table: list[Variable]) -> list[str]:
    return sorted({v.unit for v in table if v.unit is not None})


def gather(values: dict[str, Value], base: str, count: int) -> tuple:
    """(values['base[1]'], ..., values['base[count]'])."""
    return tuple(values[f"{base}[{i + 1}]"] for i in range(count))
