"""Offline estimation from logs: the vectorised replay equals the built FMU stepped row by row."""

from __future__ import annotations

import csv
import math
import random

import numpy as np
import pytest

from cosim import offline
from cosim.fmu_io import FmuInstance
from gripforce import estimator, status
from gripforce.arm_config import make_arm
from gripforce.backend import numpy_backend
from gripforce.estimator_variables import default_values, estimator_parameters

INPUTS = [f"q[{i}]" for i in (1, 2, 3)] + [f"qd[{i}]" for i in (1, 2, 3)] + [f"I[{i}]" for i in (1, 2, 3)] + ["I_jaw"]
HEADER = ["time", "q1", "q2", "q3", "qd[1]", "qd[2]", "qd[3]", "I[1]_mA", "I[2]_mA", "I[3]_mA", "I_jaw_mA", "note"]


def _close(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a - b| <= 1e-12 relative, or 1e-12 absolute near zero."""
    return np.abs(a - b) <= 1e-12 * np.maximum(1.0, np.maximum(np.abs(a), np.abs(b)))


def generated_log(n: int = 3000, seed: int = 11) -> list[list[str]]:
    """Rows of a log in mA: moving and still joints, a near-singular stretch, saturation, a frozen
    current, refused rows (NaN, empty, inf, absurd current), a gap, out-of-order and duplicate times."""
    rng = random.Random(seed)
    dt = 1e-3
    rows = []
    for k in range(n):
        t = k * dt
        q = [0.9 * math.sin(0.7 * t + 1.3 * j) + (0.4, -1.1, 0.8)[j] + 0.05 * rng.uniform(-1, 1) for j in range(3)]
        if 600 <= k < 700:  # stretched arm: sigma_min below the threshold, damped estimate
            q = [0.3, 2e-3 * math.sin(0.1 * k), -1.5e-3 * math.cos(0.1 * k)]
        if k == 650:
            q = [0.0, 0.0, 0.0]
        qd = []
        for j in range(3):
            moving = (k // 150 + j) % 3 != 0
            qd.append(rng.choice([-1, 1]) * rng.uniform(0.005, 0.4) if moving else rng.uniform(-0.004, 0.004))
        if k % 97 == 0:
            qd[k % 3] = 0.005  # exactly at the standstill threshold: moving
        currents = [1000.0 * (2.5 * math.sin(1.1 * t + j) + rng.uniform(-0.3, 0.3)) for j in range(3)]
        if k % 211 == 0:
            currents[1] = 6500.0  # beyond I_max: CURRENT_SATURATED
        jaw = 1000.0 * (1.5 + math.sin(0.4 * t))
        rows.append([t, *q, *qd, *currents, jaw])
    for k in range(1500, 1520):  # a frozen current channel
        rows[k][7] = rows[1499][7]
    text = [[repr(v) for v in row] + [""] for row in rows]
    text[123][8] = "nan"
    text[124][1] = ""
    text[900][6] = "inf"
    text[901][10] = "80000.0"  # 80 A > 10 I_jaw_max: absurd
    text[0][8] = "nan"  # refused on the very first row: start values held
    for k in (1777, 1778, 1779):
        text[k][2] = "nan"
    del text[1200:1210]  # a gap of 11 steps
    text[1990][0], text[1991][0] = text[1991][0], text[1990][0]  # out of order
    text[2400][0] = text[2399][0]  # duplicate time
    return text


def write_log(path, rows, header=HEADER):
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        writer.writerows(rows)
    return path


def fmu_replay(fmu_path, log: offline.Log, overrides: dict) -> dict:
    """The FMU initialised with row 0 and stepped once per further row, step sizes as offline's."""
    steps = offline.step_sizes(log.time)
    inputs = np.vstack([log.q, log.qd, log.current, log.current_jaw[None, :]])
    with FmuInstance(fmu_path, instance_name="offline_replay", capture_log=False) as fmu:
        refs = {name: fmu.variables[name].valueReference for name in offline.OUTPUT_NAMES}
        types = {name: fmu.variables[name].type for name in offline.OUTPUT_NAMES}
        reals = [n for n in offline.OUTPUT_NAMES if types[n] == "Real"]
        real_refs = [refs[n] for n in reals]
        in_refs = [fmu.variables[name].valueReference for name in INPUTS]
        rows = {name: [] for name in offline.OUTPUT_NAMES}

        def read():
            for name, value in zip(reals, fmu.slave.getReal(real_refs)):
                rows[name].append(value)
            rows["status"].append(fmu.slave.getInteger([refs["status"]])[0])
            rows["grip_secure"].append(bool(fmu.slave.getBoolean([refs["grip_secure"]])[0]))

        fmu.initialize({**overrides, **dict(zip(INPUTS, inputs[:, 0].tolist()))}, start_time=float(log.time[0]))
        read()
        for k in range(1, log.n_samples):
            fmu.slave.setReal(in_refs, inputs[:, k].tolist())
            try:
                fmu.slave.doStep(float(log.time[k - 1]), float(steps[k]))
            except Exception as error:  # fmi2Discard for refused inputs; outputs are still readable
                assert not log_valid_row(log, overrides, k), f"row {k}: unexpected {error!r}"
            read()
    return {name: np.array(values) for name, values in rows.items()}


def log_valid_row(log, overrides, k):
    values = {**offline.parameter_values(), **overrides}
    return bool(offline.valid_rows(log, values)[k])


@pytest.fixture(scope="module")
def log_path(tmp_path_factory):
    return write_log(tmp_path_factory.mktemp("logs") / "generated_run.csv", generated_log())


@pytest.mark.parametrize("overrides", [
    {"freeze_steps": 5},
    {"freeze_steps": 3, "estimate_moment": True, "mu": 0.6, "safety_factor": 1.5, "sigma_threshold": 0.05,
     "m_link[1]": 2.0, "m_link[2]": 1.5, "m_link[3]": 0.8, "V_link[2]": 4e-4},
    {"friction_memory": True, "freeze_steps": 4},
], ids=["defaults", "moment-selfweight", "friction-memory"])
def test_vectorised_replay_equals_the_fmu_row_by_row(estimator_fmu, log_path, overrides):
    log = offline.read_log(log_path)
    values = offline.parameter_values(f"{k}={v}" for k, v in overrides.items())
    result = offline.replay(log, values)
    reference = fmu_replay(estimator_fmu, log, overrides)

    words = result.outputs["status"]
    assert np.array_equal(words, reference["status"])
    assert np.array_equal(result.outputs["grip_secure"], reference["grip_secure"])
    for name in offline.OUTPUT_NAMES:
        ours, theirs = result.outputs[name].astype(float), reference[name].astype(float)
        assert np.isfinite(ours).all(), name
        assert _close(ours, theirs).all(), (name, np.max(np.abs(ours - theirs)))
    # the log exercised what it is meant to
    for bit in (status.NEAR_SINGULAR, status.INVALID_INPUT, status.CURRENT_SATURATED, status.SENSOR_FROZEN,
                status.STEP_SIZE_CHANGED):
        assert np.any(words & bit), status.describe(bit)
    assert (words == 0).sum() > log.n_samples // 4
    assert result.counts["invalid_input"] == 8
    spread = result.outputs["W_max"] - result.outputs["W_min"]
    assert np.any(spread > 1.0) and np.any(spread == 0.0)  # joints at standstill and all moving


def test_rows_are_reported_never_dropped(log_path):
    log = offline.read_log(log_path)
    result = offline.replay(log, offline.parameter_values())
    assert log.n_samples == 2990 and len(result.row_status) == log.n_samples
    by_row = dict(enumerate(result.row_status))

    # refused inputs: held outputs, INVALID_INPUT only, the FMU's log text
    for k in (123, 124, 900, 901, 1767, 1768, 1769):
        assert by_row[k] == "invalid_input", (k, by_row[k])
        assert result.outputs["status"][k] == status.INVALID_INPUT
        for name in ("W", "F_x", "tau[1]", "grip_secure", "sigma_min"):
            assert result.outputs[name][k] == result.outputs[name][122 if k in (123, 124) else
                                                                   899 if k in (900, 901) else 1766]
    assert "input I[2] = nan: not finite" in result.row_problems[123]
    assert "input q[1] = nan: not finite" in result.row_problems[124]
    assert "input qd[3] = inf: not finite" in result.row_problems[900]
    assert "input I_jaw = 80.0: |I_jaw| > 10 I_jaw_max" in result.row_problems[901]
    first = {name: result.outputs[name][0] for name in offline.OUTPUT_NAMES}
    assert first["status"] == status.INVALID_INPUT and first["W"] == 0.0 and first["grip_secure"] == False  # noqa: E712

    # time problems: reported, estimated as usual
    assert by_row[1200] == "gap" and "about 10 missing samples" in result.row_problems[1200]
    assert by_row[1991] == "out_of_order" and "before an earlier row" in result.row_problems[1991]
    assert by_row[1990] == "gap" and by_row[1992] == "ok"  # its own sample time comes late
    assert by_row[2400] == "duplicate_time" and by_row[2401] == "gap" and by_row[2402] == "ok"
    assert result.counts == {"invalid_input": 8, "gap": 3, "out_of_order": 1, "duplicate_time": 1, "bad_time": 0}
    assert np.isfinite(np.column_stack([result.outputs[n].astype(float) for n in offline.OUTPUT_NAMES])).all()

    text = offline.summary_text(result)
    assert "refused inputs (outputs held, status INVALID_INPUT): 8" in text
    assert "gaps (> 1.5 x median step): 3; out-of-order times: 1; duplicate times: 1" in text
    assert "ignored columns: note" in text


def test_cli_writes_csv_and_png(log_path, tmp_path, capsys):
    out = tmp_path / "run_estimate.csv"
    assert offline.main([str(log_path), "--output", str(out), "--param", "mu=0.6"]) == 0
    printed = capsys.readouterr().out
    assert "2990 samples" in printed and str(out) in printed
    assert out.with_suffix(".png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with open(out, newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 2990
    assert list(rows[0]) == ["time", *offline.OUTPUT_NAMES, "status_flags", "row_status", "row_problems"]
    result = offline.replay(offline.read_log(log_path), offline.parameter_values(["mu=0.6"]))
    for k in (5, 123, 1200, 2500):
        for name in ("W", "W_min", "F_g_required", "sigma_min"):
            assert float(rows[k][name]) == result.outputs[name][k]  # 17 digits: exact round trip
        assert rows[k]["row_status"] == result.row_status[k]
        assert int(rows[k]["status"]) == result.outputs["status"][k]
    assert rows[123]["status_flags"] == "INVALID_INPUT" and "not finite" in rows[123]["row_problems"]


def test_cli_default_output_path_and_python_m_cosim(log_path, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(offline, "RESULTS", tmp_path / "results")
    assert offline.main([str(log_path), "--no-figure"]) == 0
    assert (tmp_path / "results" / "generated_run_estimate.csv").exists()
    assert not (tmp_path / "results" / "generated_run_estimate.png").exists()
    cosim_main = pytest.importorskip("cosim.__main__")
    out = tmp_path / "via_cosim.csv"
    assert cosim_main.main(["estimate", str(log_path), "--output", str(out)]) == 0
    assert out.exists() and out.with_suffix(".png").exists()


def test_units_options_and_refusals(tmp_path, capsys):
    rows = generated_log()[:300]
    in_ma = write_log(tmp_path / "ma.csv", rows)
    plain = write_log(tmp_path / "plain.csv", rows, [h.replace("_mA", "") for h in HEADER])
    in_amps = write_log(tmp_path / "amps.csv", [[r[0], *r[1:7], *(repr(float(x) / 1000.0) if x not in ("", "nan")
                                                                     else x for x in r[7:11]), ""] for r in rows],
                        [h.replace("_mA", "_A") for h in HEADER])
    a = offline.replay(offline.read_log(in_ma), offline.parameter_values()).outputs
    b = offline.replay(offline.read_log(plain, current_unit="mA"), offline.parameter_values()).outputs
    c = offline.replay(offline.read_log(in_amps), offline.parameter_values()).outputs
    for name in offline.OUTPUT_NAMES:
        assert np.array_equal(a[name], b[name]) and np.array_equal(a[name], c[name]), name

    assert offline.main([str(plain), "--param", "eta[1]=1.5", "--no-figure"]) == 2
    assert "eta[1] = 1.5: above max" in capsys.readouterr().err
    assert offline.main([str(plain), "--param", "tau_s[2]=1.0", "--no-figure"]) == 2
    assert "below tau_c[2]" in capsys.readouterr().err
    assert offline.main([str(plain), "--param", "nonsense=1", "--no-figure"]) == 2
    write_log(tmp_path / "short.csv", [["0.0", "0.1"]], ["time", "q1"])
    assert offline.main([str(tmp_path / "short.csv"), "--no-figure"]) == 2
    assert "missing column(s) q[2]" in capsys.readouterr().err


def test_compiled_estimate_is_bit_identical_to_estimate():
    """The FMU steps with estimator.compile_estimate: the very operations of estimate(), traced once
    per parameter structure, the parameter values passed at run time."""
    rng = random.Random(3)
    for overrides in ({}, {"estimate_moment": True, "m_link[1]": 2.0, "V_link[3]": 3e-4},
                      {"qd_standstill": 0.0, "tau_s[1]": 20.0}):
        values = {**default_values(), **overrides}
        p, arm = estimator_parameters(values), make_arm(values)
        compiled = estimator.compile_estimate(p, arm)
        variants = [p] + [estimator_parameters({
            **values, "mu": rng.uniform(0.1, 1.0), "tau_s[2]": rng.uniform(9.5, 30), "k_t[3]": rng.uniform(0.1, 0.3),
            "sigma_threshold": rng.uniform(0.001, 0.1), "safety_factor": rng.uniform(1, 3)}) for _ in range(3)]
        for k in range(400):
            q = [rng.uniform(-3, 3) for _ in range(3)] if k % 10 else [0.0, rng.choice([0.0, 1e-9]), 0.0]
            qd = [rng.choice([0.0, 0.005, -0.2, rng.uniform(-0.01, 0.01)]) for _ in range(3)]
            current = [rng.uniform(-7, 7) for _ in range(3)]
            jaw = rng.uniform(-2, 7)
            variant = variants[k % len(variants)]
            assert variant.structure == p.structure
            direction = [rng.choice([-1.0, 0.0, 1.0]) for _ in range(3)]
            expected = estimator.estimate(q, qd, current, jaw, variant, arm, last_direction=direction)
            got = dict(zip(expected, compiled(q, qd, current, jaw, variant.vector(), direction)))
            for name, value in expected.items():
                assert type(got[name]) is type(value) and (got[name] == value or math.isnan(value)), (name, k)


def test_vectorised_lower_bound_stays_valid_when_a_corner_touches_the_origin():
    """W_min on arrays: a corner of the friction zonogon at the origin gives W_min ~ 0, not a spurious bound."""
    rng = np.random.default_rng(4)
    n = 20000
    force_map = [[rng.normal(size=n) * 3 for _ in range(3)] for _ in range(2)]
    band = [rng.uniform(0, 4, n) for _ in range(3)]
    signs = [np.where(rng.random(n) < 0.5, 1.0, -1.0) for _ in range(3)]
    tau = [-b * s for b, s in zip(band, signs)]
    w_min, w_max = estimator.load_interval(force_map, tau, band, numpy_backend())
    assert np.all(w_min <= 1e-12 * w_max)
    tau = [t + rng.normal(size=n) for t in tau]
    w_min, w_max = estimator.load_interval(force_map, tau, band, numpy_backend())
    a = np.stack([np.stack(row) for row in force_map])  # (2, 3, n)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    points = np.einsum("rjn,jn->rn", a, np.stack(tau))[:, None, :] + np.einsum(
        "rjn,cj,jn->rcn", a, corners, np.stack(band))
    norms = np.linalg.norm(points, axis=0)
    assert np.all(w_min <= norms.min(axis=0) + 1e-9) and np.allclose(w_max, norms.max(axis=0), rtol=1e-12)
