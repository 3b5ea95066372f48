"""The full co-simulation chain (load -> plant -> estimator): the project's master against FMPy's simulate_ssp.

    PYTHONPATH=fmu_src:. /tmp/venv/bin/python benchmarks/bench_chain.py [--scenario detach_pull] [--stop-time 60]
        [--fmus DIR] [--no-fmpy] [--libcosim]

The three FMUs are built fresh from the working tree into a temporary folder (``--fmus DIR``
uses the ones in DIR instead). The scenario (default ``detach_pull``, extended to 60 s of
simulated time at its 1 ms step with ``Scenario.with_overrides``) runs

1. through the project's master, ``cosim.master.CoSimulation(...).run()``;
2. as an SSP archive (``cosim.ssp.export_ssp``) through ``fmpy.ssp.simulate_ssp``
   (``cosim.ssp.run_fmpy``), the same FMUs and parameters, in the same process;
3. with ``--libcosim``, through libcosim (C++ master, ``cosim.ssp.run_libcosim``), for reference.

Printed per tool: wall time of the whole run (unpacking, loading, instantiating, initializing,
stepping), the stepping cost per step where the tool lets it be separated (the master: from
the end of the first step to the end of the last), and the real-time factor
RTF = simulated time / wall time (> 1: faster than real time). Then the speed-up of the
master over simulate_ssp (wall and per step). Target: >= 5x. simulate_ssp has no progress
hook: a watchdog thread prints the elapsed time every 10 s while it runs.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for _path in (ROOT, ROOT / "fmu_src"):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

from cosim import runner, ssp  # noqa: E402
from cosim.master import CoSimulation  # noqa: E402
from cosim.scenario import load_scenario  # noqa: E402
from cosim.system import grip_force_system  # noqa: E402

TARGET = 5.0
"""Required speed-up of the project's master over fmpy.ssp.simulate_ssp."""


def build_fmus(dest: Path) -> dict[str, Path]:
    from fmubuild.builder import build
    from fmubuild.specs import fmu_specs

    specs = fmu_specs()
    return {model: build(specs[model], dest) for model in runner.MODELS}


class Ticker:
    """Prints the elapsed time every ``every`` seconds while a tool without a progress hook runs."""

    def __init__(self, label: str, every: float = 10.0):
        self.label, self.every = label, every
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._tick, daemon=True)

    def _tick(self):
        started = time.perf_counter()
        while not self._stop.wait(self.every):
            print(f"  {self.label}: {time.perf_counter() - started:.0f} s elapsed ...", flush=True)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()


def run_master(scenario, fmus: dict[str, Path]) -> dict:
    started = time.perf_counter()
    simulation = CoSimulation(grip_force_system(), fmus, runner.scenario_parameters(scenario, fmus),
                              step_size=scenario.step_size, stop_time=scenario.stop_time)
    n = simulation.n_steps
    marks: dict[str, float] = {}
    report_every = max(1, n // 10)

    def progress(k: int):
        if k == 1:
            marks["first"] = time.perf_counter()
        elif k % report_every == 0:
            print(f"  master: {k}/{n} steps, {time.perf_counter() - started:.1f} s", flush=True)

    result = simulation.run(progress=progress)
    wall = time.perf_counter() - started
    stepping = time.perf_counter() - marks["first"]  # includes terminate and the result columns
    return {"result": result, "wall": wall, "steps": n, "per_step": stepping / max(1, n - 1),
            "setup": marks["first"] - started}


def run_fmpy(path: Path, n: int) -> dict:
    with Ticker("simulate_ssp"):
        started = time.perf_counter()
        result = ssp.run_fmpy(path)
        wall = time.perf_counter() - started
    return {"result": result, "wall": wall, "steps": n, "per_step": wall / n, "note": " (wall / steps)"}


def run_libcosim(path: Path, n: int) -> dict:
    from cosim.osp import quiet_libcosim

    quiet_libcosim()
    started = time.perf_counter()
    result = ssp.run_libcosim(path)
    wall = time.perf_counter() - started
    return {"result": result, "wall": wall, "steps": n, "per_step": wall / n, "note": " (wall / steps)"}


def line(name: str, run: dict, simulated: float) -> str:
    return (f"{name:<22} wall {run['wall']:8.2f} s   {run['per_step'] * 1e6:7.1f} us/step   "
            f"RTF {simulated / run['wall']:6.2f}   rows {len(run['result'])}   "
            f"estimator.W[-1] = {float(run['result']['estimator.W'][-1]):.6g} N{run.get('note', '')}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", default="detach_pull", help="scenario name (default detach_pull)")
    parser.add_argument("--stop-time", type=float, default=60.0, help="simulated time [s] (default 60)")
    parser.add_argument("--fmus", type=Path, help="folder with prebuilt FMUs (default: build fresh)")
    parser.add_argument("--no-fmpy", action="store_true", help="skip fmpy.ssp.simulate_ssp")
    parser.add_argument("--libcosim", action="store_true", help="also run libcosim (reference)")
    args = parser.parse_args(argv)

    scenario = load_scenario(args.scenario).with_overrides({"stop_time": args.stop_time})
    simulated = scenario.stop_time
    with tempfile.TemporaryDirectory(prefix="bench_chain_") as tmp:
        tmp = Path(tmp)
        if args.fmus:
            fmus = {model: args.fmus / f"{model}.fmu" for model in runner.MODELS}
        else:
            print("building the FMUs from the working tree ...", flush=True)
            fmus = build_fmus(tmp / "fmus")
        print(f"{scenario.name}: {simulated:g} s simulated at {scenario.step_size:g} s "
              f"({int(round(simulated / scenario.step_size))} steps)", flush=True)

        runs = {"project master": run_master(scenario, fmus)}
        n = runs["project master"]["steps"]
        print(line("project master", runs["project master"], simulated), flush=True)
        print(f"{'':<22} (setup {runs['project master']['setup']:.2f} s: unpack, load, instantiate, "
              f"initialize, first step)")
        if not args.no_fmpy or args.libcosim:
            archive = ssp.export_ssp(scenario, fmus, tmp / f"{scenario.name}.ssp")
        if not args.no_fmpy:
            runs["fmpy simulate_ssp"] = run_fmpy(archive, n)
            print(line("fmpy simulate_ssp", runs["fmpy simulate_ssp"], simulated), flush=True)
        if args.libcosim:
            runs["libcosim"] = run_libcosim(archive, n)
            print(line("libcosim (C++ master)", runs["libcosim"], simulated), flush=True)

    master = runs["project master"]
    for name, run in runs.items():
        if name == "project master":
            continue
        wall_ratio = run["wall"] / master["wall"]
        step_ratio = run["per_step"] / master["per_step"]
        verdict = ""
        if name == "fmpy simulate_ssp":
            verdict = f"   target >= {TARGET:g}x: {'met' if wall_ratio >= TARGET else 'NOT met'}"
        print(f"speed-up of the project master over {name}: {wall_ratio:.2f}x wall, "
              f"{step_ratio:.2f}x per step{verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
