"""Offline estimation throughput [samples/s]: the vectorised numpy path against the scalar path.

    PYTHONPATH=fmu_src:. /tmp/venv/bin/python benchmarks/bench_offline.py [--samples 1000000] [--repeat 5]

Both run ``gripforce.estimator.estimate`` on the same samples (random poses, joints moving and
at standstill, every friction band case, near-singular poses included, default parameters):

* vectorised: ``cosim.offline.replay`` on a 10^6-sample log (numpy backend in chunks, plus the
  FMU's policy: input checks, held rows, status counters; no CSV or figure), and
  ``offline.estimate_arrays`` (the equations alone);
* scalar: ``estimate`` on floats, one call per sample, over a subset; and, for information, the
  FMU's traced function (``estimator_variables.traced_estimate``) in Python and through its C
  kernel (``fmubuild.c_kernels``, built into a temporary folder; what the FMU steps with on
  Linux x86-64).

Prints samples/s of each and the ratio vectorised / scalar from one run. Target: at least 10^6
samples/s vectorised (first call and median of the repeats).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
for _path in (ROOT / "fmu_src", ROOT):
    if str(_path) not in sys.path:
        sys.path.insert(0, str(_path))

from cosim import offline  # noqa: E402
from fmubuild.c_kernels import build_kernels  # noqa: E402
from gripforce import estimator, native_kernel  # noqa: E402
from gripforce.arm_config import make_arm  # noqa: E402
from gripforce.estimator_variables import arm_geometry, estimator_parameters, traced_estimate  # noqa: E402


def synthetic_log(n: int, seed: int = 1) -> offline.Log:
    rng = np.random.default_rng(seed)
    q = rng.uniform(-2.5, 2.5, (3, n))
    q[:, ::50] *= 1e-3  # near the stretched (singular) pose
    moving = rng.random((3, n)) < 0.5
    qd = np.where(moving, rng.choice([-1.0, 1.0], (3, n)) * rng.uniform(0.005, 0.5, (3, n)),
                  rng.uniform(-0.004, 0.004, (3, n)))
    current = rng.uniform(-5.0, 5.0, (3, n))
    current_jaw = rng.uniform(0.0, 4.0, n)
    return offline.Log(Path("synthetic.csv"), np.arange(n) * 1e-3, q, qd, current, current_jaw)


def timed(function, repeat: int) -> tuple[float, list[float]]:
    runs = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        runs.append(time.perf_counter() - start)
    return runs[0], runs


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--samples", type=int, default=1_000_000)
    parser.add_argument("--scalar-samples", type=int, default=20_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)

    values = offline.parameter_values()
    log = synthetic_log(args.samples)
    n = log.n_samples

    first, runs = timed(lambda: offline.replay(log, values), args.repeat)
    replay_first, replay_median = n / first, n / statistics.median(runs)
    _, runs = timed(lambda: offline.estimate_arrays(log.q, log.qd, log.current, log.current_jaw, values),
                    args.repeat)
    arrays_median = n / statistics.median(runs)

    p, arm = estimator_parameters(values), make_arm(values)
    m = min(args.scalar_samples, n)
    rows = [(log.q[:, k].tolist(), log.qd[:, k].tolist(), log.current[:, k].tolist(), float(log.current_jaw[k]))
            for k in range(m)]
    _, runs = timed(lambda: [estimator.estimate(q, qd, c, j, p, arm) for q, qd, c, j in rows], 3)
    scalar = m / min(runs)
    compiled = traced_estimate(values)
    vector, geometry, direction = p.vector(), tuple(values[name] for name in arm_geometry()[1]), [0.0] * 3
    _, runs = timed(lambda: [compiled(q, qd, c, j, vector, direction, geometry) for q, qd, c, j in rows], 3)
    traced = m / min(runs)
    with tempfile.TemporaryDirectory(prefix="bench_offline_") as folder:
        build_kernels([compiled], Path(folder))
        kernel, kernel_name = native_kernel.accelerated(compiled, folder)
        _, runs = timed(lambda: [kernel(q, qd, c, j, vector, direction, geometry) for q, qd, c, j in rows], 3)
    in_c = m / min(runs)

    check = offline.estimate_arrays([x[:m] for x in log.q], [x[:m] for x in log.qd], [x[:m] for x in log.current],
                                    log.current_jaw[:m], values)
    worst = max(abs(check["W_min"][k] - estimator.estimate(*rows[k], p, arm)["W_min"]) for k in range(0, m, 97))

    print(f"{n} samples (vectorised), {m} samples (scalar); default parameters; "
          f"vectorised vs scalar max |dW_min| on a subset: {worst:.1e} N")
    print(f"  vectorised offline.replay        first {replay_first:12,.0f}  median {replay_median:12,.0f} samples/s")
    print(f"  vectorised estimate_arrays       median {arrays_median:12,.0f} samples/s")
    print(f"  scalar estimate() per sample     best   {scalar:12,.0f} samples/s")
    print(f"  scalar traced (FMU, Python)      best   {traced:12,.0f} samples/s")
    print(f"  scalar traced (FMU, C kernel)    best   {in_c:12,.0f} samples/s   ({kernel_name})")
    ok = min(replay_first, replay_median) >= 1e6
    print(f"ratio vectorised / scalar: {replay_median / scalar:.0f}x "
          f"(vectorised / FMU's traced scalar: {replay_median / traced:.0f}x)")
    print(f"target >= 1e6 samples/s vectorised: {'PASS' if ok else 'FAIL'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
