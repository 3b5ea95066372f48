"""Cost per communication step of the estimator FMU against a trivial pass-through FMU.

    PYTHONPATH=fmu_src:. /tmp/venv/bin/python benchmarks/bench_fmu_step.py [--steps 20000] [--rounds 7]

Both FMUs are built fresh from the working tree into a temporary folder: GripForceEstimator and
``BenchPassThrough``, a plain pythonfmu slave with the same interface counts (10 Real inputs; 20 Real,
1 Integer, 1 Boolean outputs) whose ``do_step`` copies inputs to outputs. Each step, in an
``fmpy.fmi2.FMU2Slave`` loop with value references prepared once and batched per type: setReal
(all inputs), doStep, getReal (all Real outputs), getInteger, getBoolean. The estimator is fed a
varied, valid trajectory (joints moving and at standstill), so every step is a full estimate.

The two FMUs are timed in alternating blocks in one process and the ratio of the medians is
printed, so machine noise largely cancels. Target: ratio <= 1.5.

A second, stricter reference is printed for information: the same pass-through on list storage
with batched get/set overrides (the mechanism ``gripforce.fmi_slave.TabledSlave`` uses), which
isolates the estimator's own cost from pythonfmu's per-variable getters.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for _path in (ROOT / "fmu_src", ROOT):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

PASS_THROUGH_TEMPLATE = '''
"""Benchmark reference: copies its {n_in} Real inputs to {n_real} Real, {n_int} Integer, {n_bool} Boolean outputs."""
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real, Integer, Boolean

N_IN, N_REAL, N_INT, N_BOOL = {n_in}, {n_real}, {n_int}, {n_bool}


class {class_name}(Fmi2Slave):
    author = "benchmark"
    description = "trivial pass-through"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for i in range(N_IN):
            setattr(self, f"u{{i}}", 0.0)
            self.register_variable(Real(f"u{{i}}", causality=Fmi2Causality.input))
        for i in range(N_REAL):
            setattr(self, f"y{{i}}", 0.0)
            self.register_variable(Real(f"y{{i}}", causality=Fmi2Causality.output))
        for i in range(N_INT):
            setattr(self, f"k{{i}}", 0)
            self.register_variable(Integer(f"k{{i}}", causality=Fmi2Causality.output,
                                           variability=Fmi2Variability.discrete))
        for i in range(N_BOOL):
            setattr(self, f"b{{i}}", False)
            self.register_variable(Boolean(f"b{{i}}", causality=Fmi2Causality.output,
                                           variability=Fmi2Variability.discrete))
{batched}
    def do_step(self, current_time, step_size):
{copy}
        return True
'''

PLAIN_COPY = '''        d = self.__dict__
        for i in range(N_REAL):
            d[f"y{i}"] = d[f"u{i % N_IN}"]
        for i in range(N_INT):
            d[f"k{i}"] = int(d[f"u{i % N_IN}"])
        for i in range(N_BOOL):
            d[f"b{i}"] = d[f"u{i % N_IN}"] > 0.0'''

# List storage indexed by value reference (inputs first, then Real, Integer, Boolean outputs,
# the registration order), batched get/set like TabledSlave.
BATCHED_METHODS = '''
        self.values = [0.0] * (N_IN + N_REAL) + [0] * N_INT + [False] * N_BOOL

    def get_real(self, vrs):
        values = self.values
        return [float(values[vr]) for vr in vrs]

    def get_integer(self, vrs):
        return [int(self.values[vr]) for vr in vrs]

    def get_boolean(self, vrs):
        return [bool(self.values[vr]) for vr in vrs]

    def set_real(self, vrs, values):
        store = self.values
        for vr, value in zip(vrs, values):
            store[vr] = value
'''

BATCHED_COPY = '''        v = self.values
        for i in range(N_REAL):
            v[N_IN + i] = v[i % N_IN]
        for i in range(N_INT):
            v[N_IN + N_REAL + i] = int(v[i % N_IN])
        for i in range(N_BOOL):
            v[N_IN + N_REAL + N_INT + i] = v[i % N_IN] > 0.0'''


def interface_counts(description) -> dict:
    def count(causality, type_name):
        return sum(1 for v in description.modelVariables if v.causality == causality and v.type == type_name)

    assert all(v.type == "Real" for v in description.modelVariables if v.causality == "input")
    return {"n_in": count("input", "Real"), "n_real": count("output", "Real"),
            "n_int": count("output", "Integer"), "n_bool": count("output", "Boolean")}


def build_pass_through(dest: Path, class_name: str, counts: dict, batched: bool) -> Path:
    from pythonfmu.builder import FmuBuilder

    source = dest / "src"
    source.mkdir(parents=True)
    script = source / f"{class_name.lower()}_fmu.py"  # unique module name per FMU (see fmi-tooling-facts)
    script.write_text(PASS_THROUGH_TEMPLATE.format(
        class_name=class_name, batched=BATCHED_METHODS if batched else "",
        copy=BATCHED_COPY if batched else PLAIN_COPY, **counts))
    return Path(FmuBuilder.build_FMU(script, dest=dest))


def build_estimator(dest: Path) -> Path:
    from fmubuild.builder import build
    from fmubuild.specs import fmu_specs

    return build(fmu_specs()["GripForceEstimator"], dest)


class SteppedFmu:
    """One FMU2Slave instance with batched value references by causality/type."""

    def __init__(self, path: Path, name: str):
        self.description = read_model_description(str(path))
        unzip = extract(str(path))
        self.slave = FMU2Slave(guid=self.description.guid, unzipDirectory=unzip,
                               modelIdentifier=self.description.coSimulation.modelIdentifier, instanceName=name)
        mv = self.description.modelVariables
        self.in_vrs = [v.valueReference for v in mv if v.causality == "input"]
        self.real_vrs = [v.valueReference for v in mv if v.causality == "output" and v.type == "Real"]
        self.int_vrs = [v.valueReference for v in mv if v.causality == "output" and v.type == "Integer"]
        self.bool_vrs = [v.valueReference for v in mv if v.causality == "output" and v.type == "Boolean"]
        self.slave.instantiate()
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()
        self.time = 0.0

    def run(self, inputs: list[list[float]], step: float) -> float:
        """Seconds for len(inputs) steps of set/doStep/get."""
        slave, in_vrs, real_vrs, int_vrs, bool_vrs = self.slave, self.in_vrs, self.real_vrs, self.int_vrs, self.bool_vrs
        set_real, do_step = slave.setReal, slave.doStep
        get_real, get_integer, get_boolean = slave.getReal, slave.getInteger, slave.getBoolean
        t = self.time
        start = time.perf_counter()
        for u in inputs:
            set_real(in_vrs, u)
            do_step(t, step)
            get_real(real_vrs)
            get_integer(int_vrs)
            get_boolean(bool_vrs)
            t += step
        elapsed = time.perf_counter() - start
        self.time = t
        return elapsed

    def close(self):
        self.slave.terminate()
        self.slave.freeInstance()


def estimator_trajectory(n: int, in_names: list[str], dt: float) -> list[list[float]]:
    """Valid inputs in the FMU's input order: slow sinusoidal poses, joints alternately moving and still."""
    rows = []
    for k in range(n):
        t = k * dt
        moving = [(k // 500 + j) % 3 != 0 for j in range(3)]
        values = {}
        for j in range(3):
            w = 0.5 + 0.3 * j
            values[f"q[{j + 1}]"] = 0.6 * math.sin(w * t + j) + (0.5, -0.8, 0.3)[j]
            values[f"qd[{j + 1}]"] = 0.6 * w * math.cos(w * t + j) if moving[j] else 0.0
            values[f"I[{j + 1}]"] = 2.0 * math.sin(1.7 * t + 0.4 * j) - 0.3
        values["I_jaw"] = 1.0 + 0.5 * math.sin(0.9 * t)
        rows.append([values[name] for name in in_names])
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=20000, help="steps per timed block")
    parser.add_argument("--rounds", type=int, default=7, help="alternating blocks per FMU")
    args = parser.parse_args(argv)
    dt = 1e-3

    with tempfile.TemporaryDirectory(prefix="bench_fmu_step_") as tmp:
        tmp = Path(tmp)
        estimator_path = build_estimator(tmp / "estimator")
        counts = interface_counts(read_model_description(str(estimator_path)))
        plain_path = build_pass_through(tmp / "plain", "BenchPassThrough", counts, batched=False)
        batched_path = build_pass_through(tmp / "batched", "BenchPassThroughBatched", counts, batched=True)

        fmus = {"estimator": SteppedFmu(estimator_path, "estimator"),
                "pass-through": SteppedFmu(plain_path, "plain"),
                "pass-through (batched storage)": SteppedFmu(batched_path, "batched")}
        names = {v.valueReference: v.name for v in fmus["estimator"].description.modelVariables}
        estimator_inputs = estimator_trajectory(args.steps, [names[vr] for vr in fmus["estimator"].in_vrs], dt)
        plain_inputs = [[float(i) + 0.5 * (k % 7) for i in range(counts["n_in"])] for k in range(args.steps)]
        inputs = {"estimator": estimator_inputs, "pass-through": plain_inputs,
                  "pass-through (batched storage)": plain_inputs}

        for name, fmu in fmus.items():  # warm-up
            fmu.run(inputs[name][:2000], dt)
        per_step = {name: [] for name in fmus}
        for _ in range(args.rounds):
            for name, fmu in fmus.items():
                per_step[name].append(fmu.run(inputs[name], dt) / args.steps)
        for fmu in fmus.values():
            fmu.close()

    median = {name: statistics.median(values) for name, values in per_step.items()}
    print(f"interface: {counts['n_in']} Real inputs; {counts['n_real']} Real, {counts['n_int']} Integer, "
          f"{counts['n_bool']} Boolean outputs; {args.rounds} x {args.steps} steps each, median per step:")
    for name, value in median.items():
        spread = (max(per_step[name]) - min(per_step[name])) / value
        print(f"  {name:32} {value * 1e6:8.2f} us/step  (spread {spread:.0%})")
    ratio = median["estimator"] / median["pass-through"]
    strict = median["estimator"] / median["pass-through (batched storage)"]
    print(f"ratio estimator / pass-through: {ratio:.2f}x (target <= 1.5x): {'PASS' if ratio <= 1.5 else 'FAIL'}")
    print(f"ratio estimator / pass-through (batched storage): {strict:.2f}x (information)")
    return 0 if ratio <= 1.5 else 1


if __name__ == "__main__":
    sys.exit(main())
