"""Sensor faults injected on a connection between two FMUs (for robustness runs).

A fault replaces the value a connection carries during [start, end) [s]:
``freeze`` holds the last value before the fault, ``dropout`` sends NaN, ``saturate`` pins
the reading at the rail ``level`` with the signal's sign (a sensor driven to its full scale,
e.g. by an over-current or a railed amplifier).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

KINDS = ("freeze", "dropout", "saturate")


@dataclass
class SensorFault:
    target: str
    """Connected input '<component>.<variable>', e.g. 'estimator.I[2]'."""
    kind: str
    start: float
    """[s]"""
    end: float
    """[s]"""
    level: float = math.inf
    """Rail (full scale) for 'saturate' [unit of the signal]."""
    _held: float = field(default=math.nan, repr=False)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"fault kind {self.kind!r}: expected one of {KINDS}")
        if not self.end > self.start:
            raise ValueError(f"fault on {self.target}: end {self.end} must be after start {self.start}")

    def apply(self, time: float, value: float) -> float:
        if not self.start <= time < self.end:
            self._held = value
            return value
        if self.kind == "freeze":
            return self._held
        if self.kind == "dropout":
            return math.nan
        return math.copysign(self.level, value)
