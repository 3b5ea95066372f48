"""Reproduce the paper's numeric case (Eqs. 17-31) through the built estimator FMU.

    python -m cosim.validate [--fmu artifacts/GripForceEstimator.fmu]

Prints the paper's printed value, the FMU's value and their difference side by side, and
exits 1 if any difference exceeds what the paper's printed digits allow.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

from . import paper_reference as paper
from .fmu_io import FmuInstance

DEFAULT_FMU = Path(__file__).resolve().parents[1] / "artifacts" / "GripForceEstimator.fmu"


@dataclass(frozen=True)
class Check:
    key: str
    fmu_value: float

    @property
    def printed(self) -> paper.Printed:
        return paper.PRINTED[self.key]

    @property
    def difference(self) -> float:
        return self.fmu_value - self.printed.value

    @property
    def passed(self) -> bool:
        return abs(self.difference) <= self.printed.tolerance


def paper_currents(parameters: dict) -> list[float]:
    """Motor currents [A] whose Eqs. (8)-(9) torques are the paper's Eq. (30) values."""
    torques = [paper.PRINTED[k].value for k in ("tau1", "tau2", "tau3")]
    return [t / (parameters[f"eta[{i}]"] * parameters[f"r[{i}]"] * parameters[f"k_t[{i}]"])
            for i, t in enumerate(torques, start=1)]


def jaw_current_for(grip_force: float, parameters: dict) -> float:
    """Jaw current [A] that gives squeeze force ``grip_force`` [N] through the jaw chain."""
    gain = parameters["G_jaw"] * parameters["eta_jaw"] * parameters["r_jaw"] * parameters["k_t_jaw"]
    return grip_force / gain


def run_paper_case(fmu_path: Path, mu: float, jaw_force: float = 0.0) -> dict:
    """One step of the FMU at the paper's pose and torques; returns its outputs."""
    with FmuInstance(fmu_path, instance_name=f"paper_mu_{mu}") as fmu:
        parameters = fmu.start_values("parameter")
        inputs = {f"q[{i}]": q for i, q in enumerate(paper.Q_RAD, start=1)}
        inputs.update({f"I[{i}]": c for i, c in enumerate(paper_currents(parameters), start=1)})
        inputs["I_jaw"] = jaw_current_for(jaw_force, parameters)
        fmu.initialize({**{f"l[{i}]": l for i, l in enumerate(paper.LINK_LENGTHS, start=1)}, "mu": mu, **inputs})
        fmu.step(1e-3)
        return fmu.outputs()


def paper_checks(fmu_path: Path) -> list[Check]:
    at_05 = run_paper_case(fmu_path, mu=0.5, jaw_force=paper.GRIP_FORCE_MID_RANGE)
    at_06 = run_paper_case(fmu_path, mu=0.6)
    f_y = at_05["F_y"]
    checks = [Check(f"J_y{i}", at_05[f"tau[{i}]"] / f_y) for i in (1, 2, 3)]
    checks += [Check(f"tau{i}", at_05[f"tau[{i}]"]) for i in (1, 2, 3)]
    checks += [
        Check("F_x", at_05["F_x"]),
        Check("F_y", f_y),
        Check("W", at_05["W"]),
        Check("F_g_mu_product", at_05["F_g_required"] * 0.5),
        Check("F_g_mu_product", at_06["F_g_required"] * 0.6),
        Check("F_g_min_mu05", at_05["F_g_required"]),
        Check("F_g_min_mu06", at_06["F_g_required"]),
        Check("mu_min", at_05["W"] / at_05["F_g"]),
        Check("M_wrist", at_05["W"] * paper.LINK_LENGTHS[2]),
    ]
    return checks


def format_table(checks: list[Check]) -> str:
    header = f"{'Eq.':6} {'quantity':40} {'paper':>10} {'FMU':>14} {'FMU - paper':>12} {'allowed':>9} {'unit':5} ok"
    lines = [header, "-" * len(header)]
    for c in checks:
        p = c.printed
        lines.append(f"{p.equation:6} {p.quantity:40} {p.value:10.4f} {c.fmu_value:14.6f} {c.difference:12.2e} "
                     f"{p.tolerance:9.0e} {p.unit:5} {'yes' if c.passed else 'NO'}")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--fmu", type=Path, default=DEFAULT_FMU)
    args = parser.parse_args(argv)
    if not args.fmu.exists():
        print(f"{args.fmu} not found: build it first with `python build_fmu.py`", file=sys.stderr)
        return 2
    checks = paper_checks(args.fmu)
    print(f"Paper's numeric case through {args.fmu.name} (q = 30, -45, 20 deg; l = 0.20, 0.18, 0.156 m; "
          f"qd = 0; currents giving the Eq. (30) torques)")
    print(format_table(checks))
    failed = [c for c in checks if not c.passed]
    print(f"{len(checks) - len(failed)} of {len(checks)} paper values matched within their printed digits")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
