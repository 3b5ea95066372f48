"""Offline estimation from a recorded log: the estimator's equations, vectorised over every sample.

    python -m cosim estimate LOG.csv [--current-unit mA] [--param mu=0.6 ...] [--output OUT.csv]
    PYTHONPATH=fmu_src:. python cosim/offline.py LOG.csv ...        (the same, standalone)

The log is a CSV with a header: ``time`` [s]; joint angles ``q[1]..q[n]`` (or ``q1..qn``) [rad];
joint speeds ``qd[..]`` [rad/s]; motor currents ``I[..]`` and the jaw current ``I_jaw``. Currents
are in A unless a column says otherwise with a unit suffix (``I[1]_mA``, ``I_jaw_mA``, ``_A``) or
``--current-unit mA`` applies to the columns without one. Other columns are ignored.

Parameters are the estimator FMU's defaults (its variable table), overridden by ``--param
name=value``; they are checked as the FMU checks them. The estimate is
``gripforce.estimator.estimate`` on the numpy backend, the very equations the FMU steps with, and
the log is replayed with the FMU's policy, so every output and the status word equal what the
FMU reports when it is initialised with the first row and stepped once per further row, with the
step size t[k] - t[k-1] on a 1 ns clock (``step_sizes``):

* a row with an input the FMU refuses (NaN, infinite, |qd| > qd_max, |I| > 10 I_max) keeps the
  outputs of the last valid row (the FMU's start values before any) and has status INVALID_INPUT;
* SENSOR_FROZEN (``freeze_steps``) and STEP_SIZE_CHANGED follow the FMU's counters, which only
  valid rows advance.

Rows are never dropped or reordered. Each output row carries ``row_status`` (``ok`` or codes
joined by ``|``: invalid_input, gap, out_of_order, duplicate_time, bad_time) and
``row_problems`` (the FMU's log text for refused inputs, the size of a gap, ...); a gap is an
interval beyond 1.5 times the median step. The summary on stdout counts them.

Writes ``artifacts/results/<log stem>_estimate.csv`` (time, every output, status flags, row
reports; floats with 17 significant digits) and a ``.png`` figure next to it.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO / "fmu_src") not in sys.path:
    sys.path.insert(0, str(REPO / "fmu_src"))

from gripforce import arm_config, estimator, status  # noqa: E402
from gripforce.backend import numpy_backend  # noqa: E402
from gripforce.estimator_variables import default_values, estimator_parameters, estimator_variables  # noqa: E402

RESULTS = REPO / "artifacts" / "results"
N = arm_config.N_JOINTS
GAP_FACTOR = 1.5
"""An interval beyond GAP_FACTOR times the median step is reported as a gap (missing samples)."""
CLOCK_RESOLUTION = 1e-9
"""Step sizes t[k] - t[k-1] are taken on this clock [s] (libcosim's nanoseconds), so that equal
sampling intervals give equal step sizes despite the rounding of the logged times."""
CHUNK = 1 << 14
"""Samples per vectorised call: the temporaries then stay in cache."""

_VARIABLES = {v.name: v for v in estimator_variables()}
OUTPUT_NAMES = tuple(v.name for v in estimator_variables() if v.causality == "output")
_OUTPUT_STARTS = {v.name: v.start for v in estimator_variables() if v.causality == "output"}
_CURRENT_SCALE = {"A": 1.0, "mA": 1000.0}


class LogError(ValueError):
    """The log or the options cannot be used (message for the user)."""


@dataclass
class Log:
    """Inputs by sample, currents in A; ``columns`` maps each input to the log column used."""

    path: Path
    time: np.ndarray
    q: np.ndarray  # (joints, samples)
    qd: np.ndarray
    current: np.ndarray
    current_jaw: np.ndarray
    columns: dict = field(default_factory=dict)
    ignored: list = field(default_factory=list)

    @property
    def n_samples(self) -> int:
        return self.time.shape[0]


def _find_column(header: list[str], base: str, index: int | None, current: bool):
    """(column index, unit) of an input in the header; unit None if the column names none."""
    names = [base if index is None else f"{base}[{index}]"]
    if index is not None:
        names.append(f"{base}{index}")
    suffixes = [("", None)] + ([("_mA", "mA"), ("_A", "A")] if current else [])
    for name in names:
        for suffix, unit in suffixes:
            if name + suffix in header:
                return header.index(name + suffix), unit
    return None, None


def _parse_numbers(path: Path, columns: list[int]) -> np.ndarray:
    """The given columns of all data rows as floats (rows x columns); an empty or unreadable field
    becomes NaN (reported later as a refused input). Blank lines are skipped, no row is dropped."""
    try:  # the common case, parsed in C
        return np.loadtxt(path, delimiter=",", skiprows=1, usecols=columns, ndmin=2, dtype=float)
    except ValueError:
        pass
    rows = []
    with open(path, newline="") as handle:
        reader = csv.reader(handle)
        next(reader, None)
        for record in reader:
            if not record or all(not text.strip() for text in record):
                continue
            values = []
            for k in columns:
                try:
                    values.append(float(record[k]) if k < len(record) else math.nan)
                except ValueError:
                    values.append(math.nan)
            rows.append(values)
    return np.array(rows, dtype=float).reshape(-1, len(columns))


def read_log(path: Path | str, current_unit: str = "A") -> Log:
    """Read a log CSV (see the module docstring); currents converted to A (x / 1000 for mA)."""
    path = Path(path)
    if current_unit not in _CURRENT_SCALE:
        raise LogError(f"unknown current unit {current_unit!r}: use A or mA")
    with open(path, newline="") as handle:
        header = [name.strip() for name in next(csv.reader(handle), [])]
    if not header:
        raise LogError(f"{path}: empty file, expected a CSV header")

    wanted = [("time", None, False)] + [(base, i, base == "I") for base in ("q", "qd", "I") for i in range(1, N + 1)]
    wanted.append(("I_jaw", None, True))
    found, missing = [], []
    for base, index, current in wanted:
        k, unit = _find_column(header, base, index, current)
        name = base if index is None else f"{base}[{index}]"
        if k is None:
            missing.append(name)
        found.append((name, k, (unit or current_unit) if current else None))
    if missing:
        raise LogError(f"{path}: missing column(s) {', '.join(missing)} (have: {', '.join(header)})")

    data = _parse_numbers(path, [k for _, k, _ in found])
    columns, series = {}, []
    for j, (name, k, unit) in enumerate(found):
        columns[name] = header[k] + (f" ({unit})" if unit else "")
        values = data[:, j]
        series.append(values / _CURRENT_SCALE[unit] if unit and unit != "A" else values.copy())
    used = {k for _, k, _ in found}
    ignored = [name for k, name in enumerate(header) if k not in used]
    time, q, qd, current, current_jaw = (series[0], np.array(series[1:1 + N]), np.array(series[1 + N:1 + 2 * N]),
                                         np.array(series[1 + 2 * N:1 + 3 * N]), series[1 + 3 * N])
    return Log(path, time, q, qd, current, current_jaw, columns, ignored)


def _parse_value(variable, text: str):
    text = text.strip()
    if variable.type == "Boolean":
        if text.lower() in ("1", "true", "yes", "on"):
            return True
        if text.lower() in ("0", "false", "no", "off"):
            return False
        raise LogError(f"--param {variable.name}: {text!r} is not a Boolean (true/false)")
    try:
        return int(text) if variable.type == "Integer" else float(text)
    except ValueError:
        kind = "an Integer" if variable.type == "Integer" else "a Real"
        raise LogError(f"--param {variable.name}: {text!r} is not {kind}")


def parameter_values(assignments=()) -> dict:
    """The FMU's parameter defaults with ``name=value`` overrides, checked as the FMU checks them."""
    values = {name: value for name, value in default_values().items() if _VARIABLES[name].causality == "parameter"}
    for assignment in assignments:
        name, sep, text = assignment.partition("=")
        name = name.strip()
        if not sep:
            raise LogError(f"--param {assignment!r}: expected name=value")
        if name not in values:
            raise LogError(f"--param {name}: not a parameter of the estimator FMU "
                           f"(parameters: {', '.join(sorted(values))})")
        values[name] = _parse_value(_VARIABLES[name], text)
    problems = [f"parameter {name} = {value!r}: {reason}" for name, value in values.items()
                if (reason := _VARIABLES[name].out_of_range(value))]
    problems += [f"parameter tau_s[{i}] = {values[f'tau_s[{i}]']!r}: below tau_c[{i}] = {values[f'tau_c[{i}]']!r}"
                 for i in range(1, N + 1) if values[f"tau_s[{i}]"] < values[f"tau_c[{i}]"]]
    if problems:
        raise LogError("the estimator FMU would refuse these parameters:\n  " + "\n  ".join(problems))
    return values


def estimate_arrays(q, qd, current, current_jaw, values: dict, chunk: int = CHUNK, last_direction=None) -> dict:
    """``estimator.estimate`` on the numpy backend over all samples, in chunks; outputs by name.

    The inputs must be valid (see :func:`valid_rows`): the equations are not guarded here.
    ``last_direction`` (per joint, per sample) feeds ``friction_memory`` (see :func:`motion_memory`).
    """
    params, arm, xp = estimator_parameters(values), arm_config.make_arm(values), numpy_backend()
    n_samples = np.shape(current_jaw)[0]
    out = {name: np.empty(n_samples, dtype=bool if name == "grip_secure" else np.int64 if name == "status"
                          else float) for name in OUTPUT_NAMES}
    for start in range(0, n_samples, chunk):
        part = slice(start, min(start + chunk, n_samples))
        directions = None if last_direction is None else [d[part] for d in last_direction]
        result = estimator.estimate([x[part] for x in q], [x[part] for x in qd], [x[part] for x in current],
                                    current_jaw[part], params, arm, xp, last_direction=directions)
        for name in OUTPUT_NAMES:
            out[name][part] = result[name]
    return out


def motion_memory(qd: np.ndarray, valid: np.ndarray, qd_standstill: float) -> np.ndarray:
    """Per joint and row, the direction of the joint's last motion before that row (the FMU's state
    ``estimator.last_motion_direction`` as valid rows advance it; 0 before any motion)."""
    position = np.arange(qd.shape[1])
    directions = np.zeros(qd.shape)
    for k in range(qd.shape[0]):
        moving = valid & (np.abs(qd[k]) >= qd_standstill)
        latest = np.maximum.accumulate(np.where(moving, position, -1))
        before = np.concatenate(([-1], latest[:-1]))
        directions[k] = np.where(before >= 0, np.sign(qd[k][np.maximum(before, 0)]), 0.0)
    return directions


def valid_rows(log: Log, values: dict) -> np.ndarray:
    """Rows whose inputs the FMU accepts (the vectorised ``estimator.input_problems`` == [])."""
    params = estimator_parameters(values)
    ok = np.isfinite(log.q).all(axis=0)
    ok &= (np.abs(log.qd) <= values["qd_max"]).all(axis=0)
    for k in range(N):
        ok &= np.abs(log.current[k]) <= params.current_limits[k]
    ok &= np.abs(log.current_jaw) <= params.jaw_current_limit
    return ok


def step_sizes(time: np.ndarray) -> np.ndarray:
    """Communication step of each row: NaN for the first (initialisation), else t[k] - t[k-1] on the
    CLOCK_RESOLUTION clock. The FMU replay steps with exactly these values."""
    steps = np.full(time.shape, math.nan)
    steps[1:] = np.round(np.diff(time) / CLOCK_RESOLUTION) * CLOCK_RESOLUTION
    return steps


def _runs_of_repeats(values: np.ndarray) -> np.ndarray:
    """For each element, how many elements in a row before it are equal to it (0 for the first)."""
    n = values.shape[0]
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    position = np.arange(n)
    changed = np.ones(n, dtype=bool)
    changed[1:] = values[1:] != values[:-1]
    return position - np.maximum.accumulate(np.where(changed, position, 0))


def sensor_flags(log: Log, values: dict, valid: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """SENSOR_FROZEN | STEP_SIZE_CHANGED per row, as the FMU's counters give them (valid rows only)."""
    flags = np.zeros(log.n_samples, dtype=np.int64)
    rows = np.flatnonzero(valid)
    freeze_steps = values["freeze_steps"]
    if freeze_steps > 0 and rows.size:
        channels = np.vstack([log.current, log.current_jaw[None, :]])[:, rows]
        unchanged = np.max([_runs_of_repeats(channel) for channel in channels], axis=0)
        flags[rows[unchanged >= freeze_steps]] |= status.SENSOR_FROZEN
    stepped = rows[rows > 0]  # the first row is the initialisation: no step size
    if stepped.size > 1:
        step = steps[stepped]
        changed = np.abs(step[1:] - step[:-1]) > status.STEP_SIZE_TOLERANCE * np.maximum(np.abs(step[1:]),
                                                                                       np.abs(step[:-1]))
        flags[stepped[1:][changed]] |= status.STEP_SIZE_CHANGED
    return flags


@dataclass
class Result:
    log: Log
    values: dict
    outputs: dict
    valid: np.ndarray
    row_status: np.ndarray  # str per row (object array): "ok" or codes joined by "|"
    row_problems: np.ndarray  # str per row: "" or the problems, joined by "; "
    counts: dict
    median_step: float


def _time_reports(time: np.ndarray):
    """({row: codes}, {row: texts}, median step) for bad_time, out_of_order, duplicate_time, gap."""
    codes, texts = {}, {}

    def report(k, code, text):
        codes.setdefault(int(k), []).append(code)
        texts.setdefault(int(k), []).append(text)

    finite = np.isfinite(time)
    intervals = np.diff(time)
    good = intervals[np.isfinite(intervals) & (intervals > 0)]
    median = float(np.median(good)) if good.size else math.nan
    latest = np.maximum.accumulate(np.where(finite, time, -np.inf))
    previous = np.concatenate([[-np.inf], latest[:-1]])
    for k in np.flatnonzero(~finite):
        report(k, "bad_time", f"time {float(time[k])!r} is not finite")
    for k in np.flatnonzero(finite & (time < previous)):
        report(k, "out_of_order", f"time {float(time[k])!r} s is before an earlier row's {float(previous[k])!r} s")
    for k in np.flatnonzero(finite & (time == previous)):
        report(k, "duplicate_time", f"time {float(time[k])!r} s repeats an earlier row's")
    if math.isfinite(median):
        ahead = finite & (time > previous) & np.isfinite(previous)
        for k in np.flatnonzero(ahead & (time - previous > GAP_FACTOR * median)):
            interval = float(time[k] - previous[k])
            report(k, "gap", f"gap of {interval:.6g} s before this row (about {round(interval / median) - 1} "
                             f"missing samples at the median step {median:.6g} s)")
    return codes, texts, median


def replay(log: Log, values: dict, chunk: int = CHUNK) -> Result:
    """Outputs and status per row with the FMU's policy (see the module docstring)."""
    params = estimator_parameters(values)
    valid = valid_rows(log, values)
    invalid = ~valid
    inputs = [log.q, log.qd, log.current]
    if invalid.any():  # refused rows are computed on zeros, then overwritten with the held outputs
        inputs = [np.where(invalid, 0.0, x) for x in inputs]
        current_jaw = np.where(invalid, 0.0, log.current_jaw)
    else:
        current_jaw = log.current_jaw
    memory = motion_memory(log.qd, valid, values["qd_standstill"]) if values["friction_memory"] else None
    outputs = estimate_arrays(*inputs, current_jaw, values, chunk, last_direction=memory)

    steps = step_sizes(log.time)
    outputs["status"] |= sensor_flags(log, values, valid, steps)
    if invalid.any():
        position = np.arange(log.n_samples)
        source = np.maximum.accumulate(np.where(valid, position, -1))[invalid]
        for name in OUTPUT_NAMES:
            column = outputs[name]
            held = np.where(source >= 0, column[np.maximum(source, 0)], _OUTPUT_STARTS[name])
            column[invalid] = held.astype(column.dtype)
        outputs["status"][invalid] = status.INVALID_INPUT

    codes, texts, median = _time_reports(log.time)
    for k in np.flatnonzero(invalid).tolist():
        problems = estimator.input_problems(log.q[:, k].tolist(), log.qd[:, k].tolist(), log.current[:, k].tolist(),
                                            float(log.current_jaw[k]), params, values["qd_max"])
        codes.setdefault(k, []).insert(0, "invalid_input")
        texts[k] = [f"input {name} = {value!r}: {reason}" for name, value, reason in problems] + texts.get(k, [])
    row_status = np.full(log.n_samples, "ok", dtype=object)
    row_problems = np.full(log.n_samples, "", dtype=object)
    for k in sorted(codes):
        row_status[k] = "|".join(codes[k])
        row_problems[k] = "; ".join(texts[k])
    counts = {code: sum(code in c for c in codes.values()) for code in
              ("invalid_input", "gap", "out_of_order", "duplicate_time", "bad_time")}
    return Result(log, values, outputs, valid, row_status, row_problems, counts, median)


def write_csv(path: Path, result: Result) -> Path:
    """time, every output, status_flags, row_status, row_problems; one line per log row."""
    path.parent.mkdir(parents=True, exist_ok=True)
    out = result.outputs
    numeric = np.column_stack([result.log.time] + [out[name] for name in OUTPUT_NAMES]).astype(float)
    formats = ["%.17g"] + ["%.17g" if out[name].dtype == float else "%d" for name in OUTPUT_NAMES]
    line_format = ",".join(formats) + ",%s,%s,%s\n"
    flags = {}
    for word in np.unique(out["status"]).tolist():
        flags[word] = status.describe(word)
    with open(path, "w", newline="") as handle:
        csv.writer(handle, lineterminator="\n").writerow(
            ["time", *OUTPUT_NAMES, "status_flags", "row_status", "row_problems"])
        handle.writelines(line_format % (*row, flags[word], row_status, _csv_field(problems))
                          for row, word, row_status, problems in zip(numeric.tolist(), out["status"].tolist(),
                                                                     result.row_status, result.row_problems))
    return path


def _csv_field(text: str) -> str:
    if any(c in text for c in ',"\n'):
        return '"' + text.replace('"', '""') + '"'
    return text


def write_figure(path: Path, result: Result) -> Path:
    """W with its [W_min, W_max] band; F_g vs F_g_required; slip margin; status bits."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out, t = result.outputs, result.log.time
    order = np.argsort(t, kind="stable") if (np.diff(t) < 0).any() else slice(None)
    t = t[order]
    bad = (~result.valid)[order]
    fig, axes = plt.subplots(4, 1, figsize=(10, 10), sharex=True, constrained_layout=True)

    def shade(ax, label=True):
        if bad.any():
            ax.fill_between(t, 0, 1, where=bad, transform=ax.get_xaxis_transform(), color="tab:red", alpha=0.12,
                            step="mid", label="refused input (held outputs)" if label else None)

    ax = axes[0]
    ax.fill_between(t, out["W_min"][order], out["W_max"][order], color="tab:blue", alpha=0.25, step="mid",
                    label="[W_min, W_max] (static friction band)")
    ax.plot(t, out["W"][order], color="tab:blue", lw=1, label="W")
    shade(ax)
    ax.set_ylabel("load [N]")
    ax.set_title(f"{result.log.path.name}: offline estimate ({result.log.n_samples} samples)", fontsize=10)
    ax.legend(loc="upper left", fontsize=8)

    ax = axes[1]
    ax.plot(t, out["F_g"][order], color="tab:green", lw=1, label="F_g (jaw current)")
    ax.plot(t, out["F_g_required"][order], color="tab:red", lw=1, label="F_g,required = s W / mu (Eq. 18)")
    shade(ax, label=False)
    ax.set_ylabel("grip force [N]")
    ax.legend(loc="upper left", fontsize=8)

    ax = axes[2]
    cap = 10.0
    ax.plot(t, np.minimum(out["slip_margin"][order], cap), color="tab:purple", lw=1,
            label=f"slip margin mu F_g / W (shown up to {cap:g})")
    ax.axhline(result.values["safety_factor"], color="grey", lw=0.8, ls="--", label="safety factor")
    ax.fill_between(t, 0, 1, where=~out["grip_secure"][order], transform=ax.get_xaxis_transform(),
                    color="tab:red", alpha=0.08, step="mid", label="grip not secure")
    ax.set_ylim(0, cap * 1.05)
    ax.set_ylabel("slip margin [1]")
    ax.legend(loc="upper left", fontsize=8)

    ax = axes[3]
    word = out["status"][order]
    reports = result.row_status[order]
    lanes = [(name, (word & bit) != 0) for bit, name, _ in status.FLAGS]
    flagged = reports != "ok"
    lanes += [("log: gap", flagged & np.array(["gap" in r for r in reports], dtype=bool)),
              ("log: time order", flagged & np.array(["out_of_order" in r or "duplicate" in r or "bad_time" in r
                                                      for r in reports], dtype=bool))]
    for level, (name, on) in enumerate(lanes):
        if on.any():  # one tick per row: single rows stay visible
            ax.plot(t[on], np.full(np.count_nonzero(on), level + 0.5), "|", ms=9, mew=1.2)
    ax.set_yticks([level + 0.5 for level in range(len(lanes))], [name for name, _ in lanes], fontsize=7)
    ax.set_ylim(0, len(lanes))
    ax.set_xlabel("time [s]")
    ax.set_title("status flags (FMU status word) and log reports", fontsize=9)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def summary_text(result: Result, max_listed: int = 8) -> str:
    log, out = result.log, result.outputs
    n = log.n_samples
    lines = [f"{log.path}: {n} samples"]
    if n and np.isfinite(log.time).any():
        lines[0] += (f", t = {np.nanmin(log.time):.6g} .. {np.nanmax(log.time):.6g} s, "
                     f"median step {result.median_step:.6g} s")
    lines.append("columns: " + ", ".join(f"{k} <- {v}" for k, v in log.columns.items()))
    if log.ignored:
        lines.append("ignored columns: " + ", ".join(log.ignored))
    counts = result.counts
    lines.append(f"rows with refused inputs (outputs held, status INVALID_INPUT): {counts['invalid_input']}")
    lines.append(f"gaps (> {GAP_FACTOR:g} x median step): {counts['gap']}; "
                 f"out-of-order times: {counts['out_of_order']}; duplicate times: {counts['duplicate_time']}; "
                 f"non-finite times: {counts['bad_time']}")
    words = out["status"]
    bits = [f"{name} {int(np.count_nonzero(words & bit))}" for bit, name, _ in status.FLAGS
            if np.any(words & bit)]
    lines.append("status flags set (rows): " + (", ".join(bits) if bits else "none"))
    reported = np.flatnonzero(result.row_status != "ok").tolist()
    for k in reported[:max_listed]:
        lines.append(f"  row {k} (t = {float(log.time[k])!r}): {result.row_status[k]}: {result.row_problems[k]}")
    if len(reported) > max_listed:
        lines.append(f"  ... and {len(reported) - max_listed} more rows reported (see row_status in the CSV)")
    valid = result.valid
    if valid.any():
        lines.append(f"W: mean {np.mean(out['W'][valid]):.4g} N, max {np.max(out['W'][valid]):.4g} N; "
                     f"grip secure on {np.mean(out['grip_secure'][valid]):.1%} of valid rows")
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser):
    parser.description = parser.description or __doc__.split("\n\n")[0]
    parser.add_argument("log", type=Path, help="recorded log CSV (time, q[i], qd[i], I[i], I_jaw)")
    parser.add_argument("--current-unit", choices=sorted(_CURRENT_SCALE), default="A",
                        help="unit of current columns without a unit suffix (default A)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="override an estimator FMU parameter (repeatable), e.g. mu=0.6")
    parser.add_argument("--output", type=Path, default=None,
                        help="output CSV (default artifacts/results/<log stem>_estimate.csv); the PNG goes next to it")
    parser.add_argument("--no-figure", action="store_true", help="do not write the PNG figure")


def run(args) -> int:
    try:
        values = parameter_values(args.param)
        log = read_log(args.log, args.current_unit)
    except (LogError, OSError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    result = replay(log, values)
    csv_path = args.output or RESULTS / f"{log.path.stem}_estimate.csv"
    write_csv(csv_path, result)
    written = [csv_path]
    if not args.no_figure:
        written.append(write_figure(csv_path.with_suffix(".png"), result))
    print(summary_text(result))
    print("wrote " + " and ".join(str(p) for p in written))
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="cosim/offline.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
