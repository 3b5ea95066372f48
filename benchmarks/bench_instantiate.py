"""FMU instantiation time: extract once, then instantiate + setup + init + terminate + free, repeatedly.

    PYTHONPATH=fmu_src:. /tmp/venv/bin/python benchmarks/bench_instantiate.py [--cycles 50]

The estimator FMU is built fresh from the working tree into a temporary folder, next to the
trivial pass-through FMU of ``bench_fmu_step.py`` (same interface counts). Each cycle, in an
``fmpy.fmi2.FMU2Slave``: construct (loads the binary), instantiate, setupExperiment,
enterInitializationMode, exitInitializationMode, terminate, freeInstance. Printed: the first
cycle in this process (the embedded interpreter imports the FMU's Python code) and the median of
the others, for

* the estimator with its default parameters (exitInitializationMode traces the equations once per
  parameter set; later instances with the same parameters reuse the compiled function),
* the estimator with a new parameter set every cycle (``mu`` changed: trace + compile every time),
* the pass-through FMU,

and the ratio estimator / pass-through of the medians, measured in this one run.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for _path in (ROOT / "fmu_src", ROOT, ROOT / "benchmarks"):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

from bench_fmu_step import build_estimator, build_pass_through, interface_counts  # noqa: E402


class Cycler:
    def __init__(self, path: Path):
        self.description = read_model_description(str(path))
        self.unzip = extract(str(path))
        self.mu_ref = next((v.valueReference for v in self.description.modelVariables if v.name == "mu"), None)
        self.count = 0

    def cycle(self, new_parameters: bool = False) -> float:
        self.count += 1
        start = time.perf_counter()
        slave = FMU2Slave(guid=self.description.guid, unzipDirectory=self.unzip,
                          modelIdentifier=self.description.coSimulation.modelIdentifier,
                          instanceName=f"cycle{self.count}")
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        if new_parameters:
            slave.setReal([self.mu_ref], [0.3 + 1e-6 * self.count])
        slave.exitInitializationMode()
        slave.terminate()
        slave.freeInstance()
        return time.perf_counter() - start


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cycles", type=int, default=50)
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory(prefix="bench_instantiate_") as tmp:
        tmp = Path(tmp)
        estimator_path = build_estimator(tmp / "estimator")
        counts = interface_counts(read_model_description(str(estimator_path)))
        plain_path = build_pass_through(tmp / "plain", "BenchPassThroughInit", counts, batched=False)
        estimator, plain = Cycler(estimator_path), Cycler(plain_path)

        first = {"estimator": estimator.cycle(), "pass-through": plain.cycle()}
        cases = [("estimator", lambda: estimator.cycle()),
                 ("estimator, new parameters", lambda: estimator.cycle(new_parameters=True)),
                 ("pass-through", lambda: plain.cycle())]
        runs = {name: [] for name, _ in cases}
        for k in range(args.cycles):  # interleaved in a rotating order: drifts of the machine hit all three
            for name, cycle in cases[k % 3:] + cases[:k % 3]:
                runs[name].append(cycle())

    median = {name: statistics.median(values) for name, values in runs.items()}
    print(f"{args.cycles} cycles each (construct + instantiate + setup + init + terminate + free):")
    for name, value in median.items():
        cold = f"first {first[name] * 1e3:7.2f} ms" if name in first else ""
        print(f"  {name:28} {cold:16}  median {value * 1e3:7.3f} ms")
    print(f"ratio estimator / pass-through: {median['estimator'] / median['pass-through']:.2f}x "
          f"(new parameters every time: {median['estimator, new parameters'] / median['pass-through']:.2f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
