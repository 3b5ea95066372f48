"""Accuracy figures of one co-simulation run: how well the estimate tracks the truth."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np


@dataclass(frozen=True)
class Signals:
    """Result column names for the truth and the estimate."""

    truth: str = "load.W_true"
    estimate: str = "estimator.W"
    lower: str = "estimator.W_min"
    upper: str = "estimator.W_max"
    slipping: str = "load.slipping"
    secure: str = "estimator.grip_secure"


@dataclass(frozen=True)
class Summary:
    rms_error: float
    """RMS of W - W_true [N] over the evaluation window."""
    max_error: float
    """Largest |W - W_true| [N] over the evaluation window."""
    steady_state_error: float
    """Mean of W - W_true [N] over the steady-state window (the last ``steady_fraction`` of the run)."""
    steady_state_relative: float
    """steady_state_error / mean W_true over that window [1]."""
    band_coverage: float
    """Share of samples with W_min <= W_true <= W_max [1]."""
    slip_onset: Optional[float]
    """First time the truth slips [s], None if it never does."""
    slip_alarm: Optional[float]
    """First time after start-up the estimator reports the grip not secure [s]."""
    detection_delay: Optional[float]
    """slip_alarm - slip_onset [s]; negative: the alarm came before the slip (early warning)."""
    discarded: dict = field(default_factory=dict)
    """Steps each component discarded (fmi2Discard: it refused its inputs and held its outputs)."""

    def rows(self) -> list[tuple[str, str]]:
        def fmt(value, unit, spec=".4g"):
            return "n/a" if value is None else f"{value:{spec}} {unit}".strip()

        return [
            ("RMS error of W", fmt(self.rms_error, "N")),
            ("max |error| of W", fmt(self.max_error, "N")),
            ("steady-state error of W", f"{fmt(self.steady_state_error, 'N')} ({self.steady_state_relative:.3%})"),
            ("truth inside [W_min, W_max]", f"{self.band_coverage:.2%} of samples"),
            ("slip onset (truth)", fmt(self.slip_onset, "s")),
            ("slip alarm (grip_secure false)", fmt(self.slip_alarm, "s")),
            ("detection delay", fmt(self.detection_delay, "s", "+.4g")),
            ("discarded steps", ", ".join(f"{c}: {n}" for c, n in self.discarded.items()) or "none"),
        ]


def summarize(result: np.ndarray, signals: Signals = Signals(), steady_fraction: float = 0.2,
              settle_time: float = 0.0, band_tolerance: float = 1e-3, discarded: Optional[dict] = None) -> Summary:
    """Figures over samples with time >= settle_time [s] (the start-up transient excluded).

    The truth counts as inside [W_min, W_max] within ``band_tolerance`` [N] (1 mN: a joint that
    creeps at 1e-7 rad/s after a sample is lost leaves W_min a few micronewtons above zero).
    """
    time = result["time"]
    window = time >= settle_time
    truth, estimate = result[signals.truth][window], result[signals.estimate][window]
    error = estimate - truth
    steady = time[window] >= time[-1] - steady_fraction * (time[-1] - settle_time)
    inside = ((result[signals.lower][window] <= truth + band_tolerance)
              & (truth - band_tolerance <= result[signals.upper][window]))
    onset = _first_time(time, result[signals.slipping]) if signals.slipping in result.dtype.names else None
    alarm_mask = window & ~result[signals.secure].astype(bool)
    alarm = _first_time(time, alarm_mask) if onset is not None else None
    mean_truth = float(np.mean(truth[steady]))
    steady_error = float(np.mean(error[steady]))
    return Summary(
        rms_error=float(np.sqrt(np.mean(error ** 2))),
        max_error=float(np.max(np.abs(error))),
        steady_state_error=steady_error,
        steady_state_relative=steady_error / mean_truth if mean_truth else float("nan"),
        band_coverage=float(np.mean(inside)),
        slip_onset=onset,
        slip_alarm=alarm,
        detection_delay=None if onset is None or alarm is None else alarm - onset,
        discarded=dict(discarded or {}),
    )


def _first_time(time: np.ndarray, mask: np.ndarray) -> Optional[float]:
    hits = np.flatnonzero(np.asarray(mask, dtype=bool))
    return float(time[hits[0]]) if hits.size else None


def format_summary(name: str, summary: Summary) -> str:
    rows = summary.rows()
    width = max(len(k) for k, _ in rows)
    lines = [f"Summary of scenario {name!r}", "-" * (width + 30)]
    lines += [f"{k:<{width}}  {v}" for k, v in rows]
    return "\n".join(lines)
