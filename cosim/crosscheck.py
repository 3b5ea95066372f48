"""FMI cross-check artifacts for the GripForceEstimator FMU.

    python -m cosim.crosscheck [-o artifacts/cross-check] [--fmu artifacts/GripForceEstimator.fmu]

Writes the layout of the FMI cross-check repository (what ``fmpy.cross_check`` validates):

    <out>/fmus/2.0/cs/linux64/gripforce/<version>/GripForceEstimator/
        GripForceEstimator.fmu        the FMU under test
        GripForceEstimator_in.csv     input signals (time + the 10 inputs), ramps, no jumps
        GripForceEstimator_ref.csv    reference result: the FMU's outputs on that input
        GripForceEstimator_ref.opt    StartTime, StopTime, StepSize, RelTol
        README.md                     what the case is and how it was made
    <out>/results/2.0/cs/linux64/FMPy/<FMPy version>/gripforce/<version>/GripForceEstimator/
        GripForceEstimator_out.csv, passed, README.md   FMPy importing it (a self cross-check)

The reference is produced by the FMU (``fmpy.simulate_fmu`` with ``output_interval`` = StepSize,
inputs interpolated linearly from _in.csv, default parameters) and then checked against values
computed independently of it: the paper's printed numbers (``cosim.paper_reference.PRINTED``)
for the rows of the paper's case, and a planar 3R statics formula written out here for a second
pose. Generation fails if any check fails; ``python -m cosim.crosscheck --check-only DIR``
re-runs the checks and FMPy's validator on an existing folder.
"""

from __future__ import annotations

import argparse
import math
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import paper_reference as paper

MODEL = "GripForceEstimator"
PLATFORM = "linux64"
TOOL = "gripforce"
STEP = 0.01
STOP = 4.0
REL_TOL = 1e-6
INPUTS = ["q[1]", "q[2]", "q[3]", "qd[1]", "qd[2]", "qd[3]", "I[1]", "I[2]", "I[3]", "I_jaw"]

SECOND_POSE_DEG = (45.0, -60.0, 30.0)
SECOND_FORCE = (20.0, -50.0)
"""Segment 4: another pose and load, F = (F_x, F_y) [N], checked with :func:`planar_jacobian`."""
JAW_FORCE_SECURE = 250.0
"""Segment 2: a squeeze that holds the paper's 100 N at mu = 0.5 (slip margin 1.25)."""


@dataclass(frozen=True)
class Segment:
    start: float
    """Time [s] the segment's values are reached (after a ramp from the previous segment)."""
    end: float
    values: dict
    label: str


def planar_jacobian(q, lengths) -> tuple[list[float], list[float]]:
    """(dx/dq_i, dy/dq_i) of the tool point of a planar serial arm: the rows of J (Eqs. 23-25)."""
    angles = [sum(q[:j + 1]) for j in range(len(q))]
    jx = [-sum(lengths[j] * math.sin(angles[j]) for j in range(i, len(q))) for i in range(len(q))]
    jy = [sum(lengths[j] * math.cos(angles[j]) for j in range(i, len(q))) for i in range(len(q))]
    return jx, jy


def default_parameters(fmu: Path) -> dict:
    from fmpy import read_model_description

    return {v.name: float(v.start) for v in read_model_description(str(fmu)).modelVariables
            if v.causality == "parameter" and v.type == "Real"}


def currents_for(torques, p: dict) -> list[float]:
    """Motor currents whose Eqs. (8)-(9) torques k_t r eta I are ``torques`` (default parameters)."""
    return [t / (p[f"eta[{i}]"] * p[f"r[{i}]"] * p[f"k_t[{i}]"]) for i, t in enumerate(torques, start=1)]


def jaw_current_for(force: float, p: dict) -> float:
    return force / (p["G_jaw"] * p["eta_jaw"] * p["r_jaw"] * p["k_t_jaw"])


def segments(p: dict) -> list[Segment]:
    """The input case: the paper's case, then a secure grip, the arm moving, a second pose."""
    lengths = [p[f"l[{i}]"] for i in (1, 2, 3)]
    paper_torques = [paper.PRINTED[k].value for k in ("tau1", "tau2", "tau3")]
    paper_case = {**{f"q[{i}]": q for i, q in enumerate(paper.Q_RAD, start=1)},
                  **{f"qd[{i}]": 0.0 for i in (1, 2, 3)},
                  **{f"I[{i}]": c for i, c in enumerate(currents_for(paper_torques, p), start=1)},
                  "I_jaw": jaw_current_for(paper.GRIP_FORCE_MID_RANGE, p)}
    secure = {**paper_case, "I_jaw": jaw_current_for(JAW_FORCE_SECURE, p)}
    moving = {**secure, "qd[1]": 0.2, "qd[2]": -0.15, "qd[3]": 0.1,
              **{f"I[{i}]": 1.2 * paper_case[f"I[{i}]"] for i in (1, 2, 3)}}
    q2 = [math.radians(a) for a in SECOND_POSE_DEG]
    jx, jy = planar_jacobian(q2, lengths)
    torques = [jx[i] * SECOND_FORCE[0] + jy[i] * SECOND_FORCE[1] for i in range(3)]
    second = {**{f"q[{i}]": q for i, q in enumerate(q2, start=1)}, **{f"qd[{i}]": 0.0 for i in (1, 2, 3)},
              **{f"I[{i}]": c for i, c in enumerate(currents_for(torques, p), start=1)},
              "I_jaw": jaw_current_for(JAW_FORCE_SECURE, p)}
    return [Segment(0.0, 1.0, paper_case, "the paper's case: q = (30, -45, 20) deg, Eq. (30) torques, F_g = 147 N"),
            Segment(1.1, 2.0, secure, f"paper's pose and load, squeeze {JAW_FORCE_SECURE:g} N (grip secure)"),
            Segment(2.2, 3.0, moving, "joints moving (qd != 0: Coulomb + viscous friction), currents x 1.2"),
            Segment(3.2, STOP, second, f"q = {SECOND_POSE_DEG} deg, F = {SECOND_FORCE} N")]


def input_table(p: dict) -> np.ndarray:
    """_in.csv: the segments' corner points; linear interpolation between them is the input."""
    rows = []
    for s in segments(p):
        rows.append((s.start, *[s.values[n] for n in INPUTS]))
        rows.append((s.end, *[s.values[n] for n in INPUTS]))
    return np.array(rows, dtype=[("time", np.float64)] + [(n, np.float64) for n in INPUTS])


def write_csv(path: Path, table: np.ndarray):
    """Cross-check CSV: a plain header (names as in the modelDescription), reals as repr."""
    names = table.dtype.names
    with open(path, "w") as out:
        out.write(",".join(names) + "\n")
        for row in table:
            out.write(",".join(repr(float(v)) if isinstance(v, (float, np.floating)) else str(int(v))
                               for v in row.tolist()) + "\n")


def simulate(fmu: Path, inputs: np.ndarray, step: float = STEP, stop: float = STOP) -> np.ndarray:
    """What a cross-check importer does: FMPy, communication step = StepSize, default parameters."""
    from fmpy import read_model_description, simulate_fmu

    outputs = [v.name for v in read_model_description(str(fmu)).modelVariables if v.causality == "output"]
    return simulate_fmu(str(fmu), start_time=0.0, stop_time=stop, output_interval=step, input=inputs,
                        output=outputs, validate=True)


@dataclass(frozen=True)
class Check:
    what: str
    expected: float
    got: float
    tolerance: float

    @property
    def passed(self) -> bool:
        return abs(self.got - self.expected) <= self.tolerance


def reference_checks(reference: np.ndarray, p: dict) -> list[Check]:
    """The reference rows against independent values (paper's digits; planar statics for pose 2).

    Row t holds the outputs after the step from t - StepSize, i.e. for the inputs at t - StepSize,
    so the paper's case is every row with t <= 1.0 s (the row at 0 is the initialised FMU) and
    pose 2 every row with t >= 3.2 s + StepSize. Each check is over all those rows; ``got`` is
    the value farthest from ``expected``.
    """
    time = reference["time"]
    rows = reference[time <= 1.0 + 1e-9]
    second = reference[time >= 3.2 + STEP - 1e-9]
    printed = paper.PRINTED

    def worst(what: str, expected: float, values, tolerance: float) -> Check:
        values = np.asarray(values, dtype=float)
        return Check(what, expected, float(values[np.argmax(np.abs(values - expected))]), tolerance)

    def from_paper(what: str, key: str, values) -> Check:
        return worst(f"{what}, Eq. {printed[key].equation}", printed[key].value, values, printed[key].tolerance)

    f_y = rows["F_y"]
    checks = [from_paper(f"tau[{i}]", f"tau{i}", rows[f"tau[{i}]"]) for i in (1, 2, 3)]
    checks += [from_paper(f"J_y,{i} = tau[{i}] / F_y", f"J_y{i}", rows[f"tau[{i}]"] / f_y) for i in (1, 2, 3)]
    checks += [
        from_paper("F_x", "F_x", rows["F_x"]),
        from_paper("F_y", "F_y", f_y),
        from_paper("W", "W", rows["W"]),
        from_paper("F_g_required, mu = 0.5", "F_g_min_mu05", rows["F_g_required"]),
        from_paper("F_g_required * mu", "F_g_mu_product", rows["F_g_required"] * 0.5),
        from_paper("mu_min = W / F_g", "mu_min", rows["W"] / rows["F_g"]),
        from_paper("M = W l_3", "M_wrist", rows["W"] * paper.LINK_LENGTHS[2]),
        worst("F_g from the jaw current (Eq. 22 case)", paper.GRIP_FORCE_MID_RANGE, rows["F_g"], 1e-9),
        worst("grip_secure (mu F_g = 73.5 N < W = 100 N)", 0.0, rows["grip_secure"], 0.0),
        worst("F_x at pose 2 (planar statics)", SECOND_FORCE[0], second["F_x"], 1e-9),
        worst("F_y at pose 2 (planar statics)", SECOND_FORCE[1], second["F_y"], 1e-9),
        worst("W at pose 2", math.hypot(*SECOND_FORCE), second["W"], 1e-9),
    ]
    return checks


def model_folder(out: Path, version: str) -> Path:
    return Path(out) / "fmus" / "2.0" / "cs" / PLATFORM / TOOL / version / MODEL


def result_folder(out: Path, version: str) -> Path:
    import fmpy

    return Path(out) / "results" / "2.0" / "cs" / PLATFORM / "FMPy" / fmpy.__version__ / TOOL / version / MODEL


def _readme(p: dict, checks: list[Check], version: str) -> str:
    lines = [f"# {MODEL} {version} (FMI 2.0 Co-Simulation, {PLATFORM})", "",
             "Grip-force estimator for ROV manipulators (planar 3R, Jacobian-transpose statics), built with "
             "pythonfmu by this project (`python build_fmu.py`). It needs the Python it was built for on the "
             "target machine: see resources/REQUIREMENTS.txt inside the FMU.", "",
             "## The case", "",
             f"Default parameters, communication step {STEP} s, 0 to {STOP} s. The inputs ({', '.join(INPUTS)}) "
             "are given at the corner points in `_in.csv` and interpolated linearly in between (0.1-0.2 s "
             "ramps, no discontinuities), in four segments:", ""]
    for s in segments(p):
        lines.append(f"- {s.start:g} to {s.end:g} s: {s.label}")
    lines += ["", "Row t of `_ref.csv` holds the outputs after the step from t - StepSize (inputs at t - StepSize); "
              "the row at t = 0 is the initialised FMU.", "",
              "## How the reference was made and checked", "",
              "`python -m cosim.crosscheck` ran the FMU with FMPy (`simulate_fmu`, `output_interval` = StepSize) "
              "and checked the rows of the paper's case against the paper's printed values "
              "(`cosim/paper_reference.py`, tolerance: half a unit of the last printed digit) and the rows of the "
              "second pose against planar statics computed independently of the FMU:", "",
              "| check (worst row) | expected | FMU | tolerance |", "| --- | ---: | ---: | ---: |"]
    for c in checks:
        lines.append(f"| {c.what} | {c.expected:.6g} | {c.got:.10g} | {c.tolerance:g} |")
    lines += ["", "Eq. (21) (F_g,min = 167 N at mu = 0.6) needs the parameter mu = 0.6 and is not part of this "
              "input-only case; `python -m cosim.validate` checks it.", ""]
    return "\n".join(lines)


def generate(fmu: Path, out: Path, with_result: bool = True) -> Path:
    """Write the cross-check folder for ``fmu`` under ``out``; return the model folder."""
    from fmpy import read_model_description

    description = read_model_description(str(fmu))
    if description.modelName != MODEL or description.coSimulation is None:
        raise ValueError(f"{fmu} is not a co-simulation {MODEL} FMU")
    version = description.version or "0"
    p = default_parameters(fmu)
    folder = model_folder(out, version)
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    shutil.copy2(fmu, folder / f"{MODEL}.fmu")
    inputs = input_table(p)
    write_csv(folder / f"{MODEL}_in.csv", inputs)
    reference = simulate(folder / f"{MODEL}.fmu", inputs)
    checks = reference_checks(reference, p)
    failed = [c for c in checks if not c.passed]
    if failed:
        raise AssertionError("the reference does not reproduce the independent values:\n  " +
                             "\n  ".join(f"{c.what}: expected {c.expected}, got {c.got}" for c in failed))
    write_csv(folder / f"{MODEL}_ref.csv", reference)
    (folder / f"{MODEL}_ref.opt").write_text(f"StartTime,0.0\nStopTime,{STOP!r}\nStepSize,{STEP!r}\nRelTol,{REL_TOL!r}\n")
    (folder / "README.md").write_text(_readme(p, checks, version))
    if with_result:
        import fmpy

        results = result_folder(out, version)
        if results.exists():
            shutil.rmtree(results)
        results.mkdir(parents=True)
        write_csv(results / f"{MODEL}_out.csv", simulate(folder / f"{MODEL}.fmu", read_input_csv(folder)))
        (results / "passed").write_text("")
        (results / "README.md").write_text(
            f"FMPy {fmpy.__version__} imported {MODEL} {version} with `simulate_fmu(..., input=<_in.csv>, "
            f"output_interval={STEP})` and reproduced `_ref.csv` (`python -m cosim.crosscheck`).\n")
    return folder


def read_input_csv(folder: Path) -> np.ndarray:
    from fmpy.util import read_csv

    return read_csv(str(Path(folder) / f"{MODEL}_in.csv"))


def validate(out: Path) -> tuple[int, int, list[str]]:
    """FMPy's cross-check validator on the folder: (FMUs, results, problems)."""
    from fmpy.cross_check.validate_vendor_repo import validate_repo

    return validate_repo(str(out))


def main(argv=None) -> int:
    from .runner import ARTIFACTS, built_fmus

    parser = argparse.ArgumentParser(prog="python -m cosim.crosscheck", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-o", "--output", type=Path, default=ARTIFACTS / "cross-check")
    parser.add_argument("--fmu", type=Path, help="default: artifacts/GripForceEstimator.fmu (built if missing)")
    parser.add_argument("--no-result", action="store_true", help="do not write FMPy's results/ folder")
    parser.add_argument("--check-only", action="store_true", help="only validate an existing folder")
    args = parser.parse_args(argv)
    if not args.check_only:
        fmu = args.fmu or built_fmus()[MODEL]
        folder = generate(fmu, args.output, with_result=not args.no_result)
        print(f"wrote {folder}")
    fmus, results, problems = validate(args.output)
    for problem in problems:
        print(f"  {problem}")
    print(f"fmpy.cross_check.validate_repo: {fmus} FMU(s), {results} result(s), {len(problems)} problem(s)")
    return 1 if problems or fmus == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
