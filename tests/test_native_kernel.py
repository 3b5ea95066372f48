"""The C kernels in the estimator FMU give the traced Python's results bit for bit, and fall back.

fmubuild.c_kernels translates the functions estimator.compile_estimate traces (one per parameter
structure) to C at build time; gripforce.native_kernel steps them through ctypes. These tests
compare every result with the Python function (type and bits, NaN with NaN) and with
estimator.estimate itself, over random and edge-case inputs, parameter values and arm geometries,
and check each way the FMU falls back to Python.
"""
from __future__ import annotations

import math
import platform
import random
import shutil
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from cosim.master import CoSimulation
from cosim.runner import scenario_parameters
from cosim.scenario import load_scenario
from cosim.system import grip_force_system
from fmubuild.c_kernels import NotTranslatable, build_kernels, translate
from gripforce import arm_config, estimator, native_kernel
from gripforce.estimator_variables import estimator_parameters, structure_examples, traced_estimate

pytestmark = pytest.mark.skipif(
    sys.platform != "linux" or platform.machine() != "x86_64", reason="the kernels are built for linux x86-64"
)

GEOMETRY_NAMES = [v.name for v in arm_config.arm_parameters()]
EDGE_VALUES = [0.0, -0.0, 1e-300, -1e-300, 5e-324, 1e300, float("nan"), float("inf"), -float("inf")]


@pytest.fixture(scope="module")
def kernel_folder(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("kernels")
    build_kernels([traced_estimate(values) for values in structure_examples()], folder)
    return folder


def outcome(function, arguments):
    """('ok', results) or ('raises', exception type)."""
    try:
        return "ok", function(*arguments)
    except (ArithmeticError, ValueError) as error:
        return "raises", type(error)


def identical(a, b) -> bool:
    if a[0] != b[0]:
        return False
    if a[0] == "raises":
        return a[1] is b[1]
    return len(a[1]) == len(b[1]) and all(
        type(x) is type(y) and (x == y and math.copysign(1.0, x) == math.copysign(1.0, y) or x != x and y != y)
        for x, y in zip(a[1], b[1]))


def random_inputs(rng: random.Random, edge: bool):
    def value(low, high):
        return rng.choice(EDGE_VALUES) if edge and rng.random() < 0.2 else rng.uniform(low, high)
    q = [value(-3.2, 3.2) for _ in range(3)] if rng.random() < 0.9 else [0.0, rng.choice([0.0, 1e-9]), 0.0]
    qd = [rng.choice([0.0, 0.005, -0.005, 0.2, value(-0.02, 0.02)]) for _ in range(3)]
    current = [value(-8, 8) for _ in range(3)]
    return q, qd, current, value(-3, 8), [rng.choice([-1.0, 0.0, 1.0]) for _ in range(3)]


def parameter_variant(rng: random.Random, values: dict) -> dict:
    return {**values, "mu": rng.choice([0.5, rng.uniform(0.05, 1.5)]), "tau_s[2]": rng.uniform(10.0, 30.0),
            "k_t[3]": rng.uniform(0.05, 0.3), "sigma_threshold": rng.uniform(1e-4, 0.1),
            "safety_factor": rng.uniform(1.0, 3.0), "qd_standstill": rng.choice([0.0, 1e-3, 0.01]),
            "l[1]": rng.uniform(0.05, 1.5), "l[2]": rng.uniform(0.05, 1.5), "l[3]": rng.uniform(0.01, 0.5)}


@pytest.mark.parametrize("example", range(len(structure_examples())))
def test_kernel_gives_the_traced_python_bit_for_bit(kernel_folder, example):
    values = structure_examples()[example]
    python = traced_estimate(values)
    kernel, reason = native_kernel.accelerated(python, str(kernel_folder))
    assert reason.startswith("C kernel"), reason
    handed_over = count_hand_overs(kernel)
    rng = random.Random(example)
    for k in range(1500):
        variant = parameter_variant(rng, values) if k % 3 else values
        parameters = estimator_parameters(variant).vector()
        geometry = tuple(variant[name] for name in GEOMETRY_NAMES)
        edge = k % 5 == 4
        q, qd, current, jaw, direction = random_inputs(rng, edge=edge)
        arguments = (q, qd, current, jaw, parameters, direction, geometry)
        before = len(handed_over)
        assert identical(outcome(kernel, arguments), outcome(python, arguments)), (k, arguments)
        assert edge or len(handed_over) == before, "the C kernel handed a plain case over to Python"
    assert len(handed_over) < 300 // 2, "most edge cases must run in C too"


def count_hand_overs(kernel) -> list:
    """Record each call the kernel hands over to its Python function (where Python would raise)."""
    calls, python = [], kernel.__globals__["_python_function"]

    def counted(*arguments):
        calls.append(arguments)
        return python(*arguments)
    kernel.__globals__["_python_function"] = counted
    return calls


@pytest.mark.parametrize("example", range(len(structure_examples())))
def test_kernel_gives_estimate_itself(kernel_folder, example):
    values = structure_examples()[example]
    kernel, _ = native_kernel.accelerated(traced_estimate(values), str(kernel_folder))
    rng = random.Random(100 + example)
    for k in range(300):
        variant = parameter_variant(rng, values)
        p, arm = estimator_parameters(variant), arm_config.make_arm(variant)
        q, qd, current, jaw, direction = random_inputs(rng, edge=False)
        expected = estimator.estimate(q, qd, current, jaw, p, arm, last_direction=direction)
        got = kernel(q, qd, current, jaw, p.vector(), direction, tuple(variant[n] for n in GEOMETRY_NAMES))
        assert identical(("ok", tuple(expected.values())), ("ok", got)), k


def test_paper_case_through_the_kernel(kernel_folder):
    """Eq. (30): the torques (-50.25, -32.93, -15.54) N.m at q = (30, -45, 20) deg give F = (0, -100) N."""
    values = {**structure_examples()[0], "eta[1]": 1.0, "eta[2]": 1.0, "eta[3]": 1.0, "r[1]": 1.0,
              "r[2]": 1.0, "r[3]": 1.0, "k_t[1]": 1.0, "k_t[2]": 1.0, "k_t[3]": 1.0}
    kernel, _ = native_kernel.accelerated(traced_estimate(values), str(kernel_folder))
    q = [math.radians(a) for a in (30.0, -45.0, 20.0)]
    arm = arm_config.make_arm(values)
    torques = [sum(row[j] * f for row, f in zip(arm.jacobian(q)[:2], (0.0, -100.0))) for j in range(3)]
    assert [round(t, 2) for t in torques] == [-50.25, -32.93, -15.54]
    p = estimator_parameters(values)
    out = dict(zip([v for v in estimator.estimate(q, [0.0] * 3, torques, 0.0, p, arm)],
                   kernel(q, [0.0] * 3, torques, 0.0, p.vector(), [0.0] * 3, (0.20, 0.18, 0.156))))
    assert out["F_x"] == pytest.approx(0.0, abs=1e-9) and out["F_y"] == pytest.approx(-100.0, rel=1e-12)
    assert out["W"] == pytest.approx(100.0, rel=1e-12)


CHECKED_SOURCE = """def estimate_compiled(step, parameters):
    x, y = step
    k, = parameters
    v1 = x / y
    v2 = _sqrt(x)
    v3 = (1 if v1 > k else 0)
    v4 = v1 >= k
    v5 = v3 + v3
    if v4:
        v6 = _acos(k)
    else:
        v6 = -v2
    return (v1, v2, v5, v4, v6, _max(v1, v2, k))
"""


def python_function(source: str):
    namespace = {"_sqrt": math.sqrt, "_acos": math.acos, "_max": max}
    exec(compile(source, "<test>", "exec"), namespace)
    function = namespace["estimate_compiled"]
    function.source = source
    return function


def test_where_python_raises_the_kernel_hands_over_to_python(tmp_path):
    """Division by zero, sqrt and acos outside their domain: Python raises, so the kernel hands over;
    max() keeps the first of equal values (signed zeros show it), as builtins.max does."""
    python = python_function(CHECKED_SOURCE)
    build_kernels([python], tmp_path)
    kernel, reason = native_kernel.accelerated(python, str(tmp_path))
    assert reason.startswith("C kernel")
    handed_over = count_hand_overs(kernel)
    cases = [((2.0, 4.0), (0.1,)), ((2.0, 0.0), (0.1,)), ((-0.0, 1.0), (0.1,)), ((-1.0, 1.0), (0.1,)),
             ((3.0, 1.0), (2.5,)), ((3.0, 1.0), (0.9,)), ((float("nan"), 1.0), (0.1,)), ((1.0, -0.0), (0.1,)),
             ((-0.0, 1.0), (0.0,)), ((-0.0, 1.0), (-0.0,)), ((0.0, 1.0), (-0.0,))]
    for step, parameters in cases:
        got, expected = outcome(kernel, (step, parameters)), outcome(python, (step, parameters))
        assert identical(got, expected), (step, parameters, got, expected)
    assert outcome(kernel, ((2.0, 0.0), (0.1,))) == ("raises", ZeroDivisionError)
    assert outcome(kernel, ((3.0, 1.0), (2.5,))) == ("raises", ValueError)
    assert [type(v) for v in kernel((2.0, 4.0), (0.1,))] == [float, float, int, bool, float, float]
    assert [step for step, _ in handed_over] == [(2.0, 0.0), (-1.0, 1.0), (3.0, 1.0), (1.0, -0.0), (2.0, 0.0),
                                                 (3.0, 1.0)]


@pytest.mark.parametrize("line, reason", [
    ("    v1 = _hypot(x, y)", "call _hypot"),
    ("    v1 = (1 if x > y else 0.0)", "conditional of i and f"),
    ("    v1 = x & y", "& or | on a float"),
    ("    v1 = x ** y", "operator Pow"),
    ("    v1 = x < y < 1.0", "chained"),
])
def test_what_cannot_be_reproduced_is_not_translated(tmp_path, line, reason):
    source = f"def estimate_compiled(step):\n    x, y = step\n{line}\n    return (v1,)\n"
    with pytest.raises(NotTranslatable, match=reason):
        translate(source, "f")
    python = python_function(source)
    build_kernels([python], tmp_path)
    function, why = native_kernel.accelerated(python, str(tmp_path))
    assert function is python and "no C translation" in why


def test_fallbacks_name_their_reason(kernel_folder, tmp_path, monkeypatch):
    python = traced_estimate(structure_examples()[0])
    assert native_kernel.accelerated(python, None) == (python, "Python kernel (no resources folder)")
    function, reason = native_kernel.accelerated(python, str(tmp_path))
    assert function is python and native_kernel.INDEX_NAME in reason
    other = estimator.compile_estimate(estimator_parameters(structure_examples()[0]),
                                       arm_config.make_arm(structure_examples()[0]))
    function, reason = native_kernel.accelerated(other, str(kernel_folder))
    assert function is other and "no C translation" in reason
    elsewhere = shutil.copytree(kernel_folder, tmp_path / "elsewhere")
    monkeypatch.setattr(native_kernel.platform, "machine", lambda: "aarch64")
    function, reason = native_kernel.accelerated(python, str(elsewhere))
    assert function is python and "aarch64" in reason


def test_constants_are_copied_again_when_they_change(kernel_folder):
    values = structure_examples()[0]
    python = traced_estimate(values)
    kernel, _ = native_kernel.accelerated(python, str(kernel_folder))
    q, qd, current, jaw, direction = [0.4, -0.6, 0.3], [0.0] * 3, [1.0, 2.0, 3.0], 1.0, [0.0] * 3
    geometry = (0.2, 0.18, 0.156)
    mutable = list(estimator_parameters(values).vector())
    first = kernel(q, qd, current, jaw, mutable, direction, geometry)
    mutable[0] *= 2.0  # k_t[1] doubled in place: a list is never trusted to be unchanged
    assert kernel(q, qd, current, jaw, mutable, direction, geometry) == python(q, qd, current, jaw, mutable,
                                                                                 direction, geometry) != first
    longer = (0.4, 0.18, 0.156)
    assert kernel(q, qd, current, jaw, tuple(mutable), direction, longer) == python(
        q, qd, current, jaw, tuple(mutable), direction, longer)


def without_kernels(fmu: Path, destination: Path) -> Path:
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(destination, "w", zipfile.ZIP_DEFLATED) as target:
        for info in source.infolist():
            if info.filename != f"resources/{native_kernel.INDEX_NAME}":
                target.writestr(info, source.read(info))
    return destination


def test_co_simulation_is_identical_with_and_without_the_kernels(built_fmus, tmp_path):
    python_only = dict(built_fmus, GripForceEstimator=without_kernels(
        built_fmus["GripForceEstimator"], tmp_path / "GripForceEstimator.fmu"))
    scenario = load_scenario("lift_through_water").with_overrides({"stop_time": 1.5})
    results = []
    for fmus in (built_fmus, python_only):
        simulation = CoSimulation(grip_force_system(), fmus, scenario_parameters(scenario, fmus),
                                  step_size=scenario.step_size, stop_time=scenario.stop_time)
        results.append(simulation.run())
    with_kernel, python = results
    for name in with_kernel.dtype.names:
        assert np.array_equal(with_kernel[name], python[name], equal_nan=True), name


def test_the_fmu_says_which_kernel_it_steps_with(built_fmus, tmp_path):
    from fmpy import simulate_fmu

    for fmu, expected in ((built_fmus["GripForceEstimator"], "steps with the C kernel"),
                          (without_kernels(built_fmus["GripForceEstimator"], tmp_path / "E.fmu"),
                           "steps with the Python kernel")):
        messages = []
        simulate_fmu(str(fmu), stop_time=0.002, output_interval=0.001, debug_logging=True,
                     logger=lambda *args: messages.append(args[-1].decode() if isinstance(args[-1], bytes)
                                                          else str(args[-1])))
        assert any(expected in m for m in messages), messages


def test_copies_of_the_same_library_are_loaded_once(kernel_folder, tmp_path):
    """FMPy extracts an FMU to a new folder per run: the kernel library is not mapped again each time."""
    python = traced_estimate(structure_examples()[0])
    copies = []
    for k in range(3):
        copy = shutil.copytree(kernel_folder, tmp_path / f"run{k}")
        native_kernel.accelerated(python, str(copy))
        copies.append(native_kernel._LIBRARIES[str(copy)][0])
    assert copies[0] is copies[1] is copies[2]
