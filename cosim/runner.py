"""Run a scenario through the project's master: parameters, results CSV, figure, summary."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from .master import CoSimulation, write_csv
from .metrics import Summary, format_summary, summarize
from .nominal import apply_mismatch, matching_estimator_parameters, plant_design_from_fmu
from .scenario import PROFILE_NUMBERS, Scenario
from .system import grip_force_system

REPO = Path(__file__).resolve().parents[1]
ARTIFACTS = REPO / "artifacts"
MODELS = ("GripForceLoad", "GripForcePlant", "GripForceEstimator")


def built_fmus(artifacts: Path = ARTIFACTS, rebuild: bool = False) -> dict[str, Path]:
    """The system's FMUs in ``artifacts``; builds the missing ones with build_fmu.py's builder."""
    paths = {model: artifacts / f"{model}.fmu" for model in MODELS}
    missing = [m for m, p in paths.items() if rebuild or not p.exists()]
    if missing:
        sys.path.insert(0, str(REPO / "fmu_src"))
        from fmubuild.builder import build
        from fmubuild.specs import fmu_specs

        specs = fmu_specs()
        for model in missing:
            build(specs[model], artifacts)
    return paths


def add_export_arguments(parser, output_help: str) -> None:
    """The arguments of a command that exports a scenario for another tool (SSP, OSP)."""
    parser.add_argument("scenario")
    parser.add_argument("-o", "--output", type=Path, help=output_help)
    parser.add_argument("--stop-time", type=float)
    parser.add_argument("--artifacts", type=Path, default=ARTIFACTS, help="where the FMUs are (built if missing)")


def export_inputs(args) -> tuple[Scenario, dict[str, Path]]:
    """The scenario (up to --stop-time) and the FMUs an export command given those arguments writes."""
    from .scenario import load_scenario_until

    return load_scenario_until(args.scenario, args.stop_time), built_fmus(args.artifacts)


def run_to_csv(tool: str, simulate, out: Path, verbose: bool) -> int:
    """``simulate()`` (another tool's run, libcosim's log kept only if ``verbose``), timed, written
    to ``out`` in FMPy's CSV layout; prints what it did and returns exit code 0."""
    import time

    if not verbose:
        from .osp import quiet_libcosim

        quiet_libcosim()
    started = time.perf_counter()
    result = simulate()
    elapsed = time.perf_counter() - started
    write_csv(out, result)
    print(f"{tool}: {len(result)} rows in {elapsed:.2f} s; wrote {out}")
    return 0


def scenario_parameters(scenario: Scenario, fmus: dict[str, Path]) -> dict[str, object]:
    """'<component>.<variable>' values: profile, matched estimator, mismatch, then the scenario's own."""
    parameters: dict[str, object] = {"load.profile": PROFILE_NUMBERS[scenario.load_profile]}
    if scenario.estimator_matches_plant:
        self_weight = bool(scenario.parameters.get("plant.self_weight", True))
        matched = matching_estimator_parameters(plant_design_from_fmu(fmus["GripForcePlant"]), self_weight)
        matched = apply_mismatch(matched, scenario.mismatch)
        parameters.update({f"estimator.{k}": v for k, v in matched.items()})
    elif scenario.mismatch:
        raise ValueError(f"{scenario.name}: a mismatch needs estimator_matches_plant = true")
    parameters.update(scenario.parameters)
    return parameters


def run(scenario: Scenario, fmus: dict[str, Path], progress: bool = False) -> tuple[np.ndarray, Summary]:
    """Co-simulate ``scenario``; steps a component discarded are counted in the summary."""
    simulation = CoSimulation(grip_force_system(), fmus, scenario_parameters(scenario, fmus),
                              step_size=scenario.step_size, stop_time=scenario.stop_time)
    if progress:
        from tqdm import tqdm

        with tqdm(total=simulation.n_steps, unit="step", desc=scenario.name, mininterval=0.5,
                  disable=simulation.n_steps < 2000) as bar:
            result = simulation.run(progress=lambda k: bar.update(1))
    else:
        result = simulation.run()
    discarded: dict[str, int] = {}
    for _, component in simulation.discards:
        discarded[component] = discarded.get(component, 0) + 1
    return result, summarize(result, settle_time=scenario.settle_time, discarded=discarded)


def write_outputs(scenario: Scenario, result: np.ndarray, summary: Summary, out_dir: Path) -> tuple[Path, Path]:
    from .figures import scenario_figure

    out_dir.mkdir(parents=True, exist_ok=True)
    csv_path, png_path = out_dir / f"{scenario.name}.csv", out_dir / f"{scenario.name}.png"
    write_csv(csv_path, result)
    scenario_figure(result, summary, f"{scenario.name}: {scenario.description}", png_path)
    return csv_path, png_path


def report(scenario: Scenario, summary: Summary) -> str:
    return format_summary(scenario.name, summary)
