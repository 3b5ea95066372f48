"""Drive-train plant: design (python-control) vs analytic, run time vs python-control, statics.

Run: PYTHONPATH=fmu_src:. python -m pytest tests/test_drivetrain.py
"""

from __future__ import annotations

import ast
import json
import math
import subprocess
import sys
from pathlib import Path

import control as ct
import numpy as np
import pytest

from models import design
from models.arm_statics import ArmStatics, link_inertia_about_joints
from models.drivetrain import DriveTrainPlant
from models.parameters import PAPER_POSE_DEG, bravo_defaults, params_from_dict

ROOT = Path(__file__).resolve().parents[1]
RUNTIME_MODULES = ("__init__", "arm_statics", "drivetrain", "friction", "hydrodynamics", "loads", "parameters")
PAPER_Q = [math.radians(a) for a in PAPER_POSE_DEG]
PAPER_WRENCH = (0.0, -100.0, 0.0)
PAPER_TAU = (-50.25, -32.93, -15.54)
"""Eq. (30) [N.m]."""
LINEAR = dict(friction=False, directional_efficiency=False, saturation=False)


@pytest.fixture(scope="module")
def params():
    return bravo_defaults()


@pytest.fixture(scope="module")
def weightless(params):
    return params.without_link_weights()


@pytest.fixture(scope="module")
def design_dict(params):
    return design.plant_design(params)


@pytest.fixture(scope="module")
def weightless_design(weightless):
    return design.plant_design(weightless, analyse=False)


def torque_per_amp(joint):
    return joint.gear.eta * joint.gear.r * joint.motor.k_t


def b_eq(joint):
    return joint.friction.b_v + joint.gear.r ** 2 * joint.motor.b_m


def independent_jacobian_y(q, lengths):
    """Row y of Eq. (25), written out."""
    a1, a2, a3 = q[0], q[0] + q[1], q[0] + q[1] + q[2]
    l1, l2, l3 = lengths
    return [l1 * math.cos(a1) + l2 * math.cos(a2) + l3 * math.cos(a3),
            l2 * math.cos(a2) + l3 * math.cos(a3), l3 * math.cos(a3)]


# --------------------------------------------------------------------------- architecture

def test_runtime_modules_import_only_stdlib_relative_or_gripforce():
    allowed = {"__future__", "math", "json", "dataclasses", "typing", "gripforce"}
    for name in RUNTIME_MODULES:
        tree = ast.parse((ROOT / "models" / f"{name}.py").read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                roots = {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom):
                if node.level > 0:
                    continue
                roots = {node.module.split(".")[0]}
            else:
                continue
            assert roots <= allowed, f"models/{name}.py imports {roots - allowed}"


def test_runtime_runs_without_numpy_or_control(design_dict, tmp_path):
    path = design.save_design(design_dict, tmp_path / "plant.json")
    script = (
        "import sys\n"
        "sys.modules['numpy'] = None; sys.modules['control'] = None; sys.modules['scipy'] = None\n"
        "from models.drivetrain import DriveTrainPlant\n"
        "from models.loads import make_load_profile\n"
        f"p = DriveTrainPlant.from_json({str(path)!r})\n"
        "load = make_load_profile('paper_static_100N')\n"
        "o = p.set_equilibrium(p.outputs().q, load(0.0).wrench, 150.0)\n"
        "for k in range(10): o = p.step(o.q, 150.0, load(k * p.dt).wrench)\n"
        "print(o.current[0])\n"
    )
    env = {"PYTHONPATH": f"{ROOT / 'fmu_src'}:{ROOT}", "PATH": "/usr/bin:/bin"}
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=60)
    assert out.returncode == 0, out.stderr
    assert float(out.stdout) < 0.0


def test_design_dict_is_json_and_params_round_trip(design_dict, params):
    text = json.dumps(design_dict)
    a, b = DriveTrainPlant(design_dict), DriveTrainPlant.from_json(text)
    for _ in range(50):
        oa, ob = a.step(PAPER_Q, 100.0, PAPER_WRENCH), b.step(PAPER_Q, 100.0, PAPER_WRENCH)
    assert oa == ob
    assert params_from_dict(json.loads(json.dumps(params.as_dict()))) == params


# --------------------------------------------------------------------------- time constants

@pytest.mark.parametrize("i", range(3))
def test_electrical_time_constant_is_L_over_R(params, i):
    motor = params.joints[i].motor
    tau_e = motor.L / motor.R
    t = np.linspace(0.0, 10.0 * tau_e, 20001)
    resp = ct.step_response(design.locked_rotor_state_space(motor), t)
    current = np.asarray(resp.outputs).ravel()
    assert current[-1] == pytest.approx(1.0 / motor.R, rel=1e-4)
    t63 = np.interp((1.0 - math.exp(-1.0)) / motor.R, current, t)
    assert t63 == pytest.approx(tau_e, rel=1e-3)
    # in the full drive model the fast pole is the electrical one, slightly shifted by back-EMF
    assert design.time_constants(motor, params.joints[i].gear, params.joints[i].friction,
                                 params.joints[i].J_load)["tau_e_model"] == pytest.approx(tau_e, rel=0.03)


@pytest.mark.parametrize("i", range(3))
def test_mechanical_time_constant_and_speed_gain(params, i):
    j = params.joints[i]
    m, g = j.motor, j.gear
    J_eq = j.J_load + g.r ** 2 * m.J_m
    k_phi2 = g.eta * g.r ** 2 * m.k_t * m.k_e
    tau_m = J_eq * m.R / (k_phi2 + m.R * b_eq(j))
    speed_per_volt = g.eta * g.r * m.k_t / (m.R * b_eq(j) + k_phi2)
    # exact poles of L J s^2 + (R J + L b) s + (R b + eta r^2 k_t k_e) = 0
    exact = np.roots([m.L * J_eq, m.R * J_eq + m.L * b_eq(j), m.R * b_eq(j) + k_phi2])
    model = [p for p in design.joint_state_space(j).poles() if abs(p) > 1e-9]
    assert sorted(model, key=abs) == pytest.approx(sorted(exact, key=abs), rel=1e-9)
    # step response of the speed to a 1 V step: final value K_v; 63 % time ~ sum of the two
    # time constants = (R J + L b) / (R b + eta r^2 k_t k_e), ~ tau_m (tau_e << tau_m)
    t = np.linspace(0.0, 12.0 * tau_m, 40001)
    speed = np.asarray(ct.step_response(design.joint_state_space(j)[1, 0], t).outputs).ravel()
    assert speed[-1] == pytest.approx(speed_per_volt, rel=1e-4)
    t63 = np.interp((1.0 - math.exp(-1.0)) * speed[-1], speed, t)
    assert t63 == pytest.approx(tau_m, rel=0.005)
    slow = design.time_constants(m, g, j.friction, j.J_load)["tau_m_model"]
    assert slow == pytest.approx(tau_m - m.L / m.R, rel=0.01)
    assert design.time_constants(m, g, j.friction, j.J_load)["tau_m"] == pytest.approx(tau_m, rel=1e-12)


# --------------------------------------------------------------------------- controllers

@pytest.mark.parametrize("i", range(3))
def test_joint_loop_stable_with_bandwidth_and_margins(design_dict, params, i):
    a = design_dict["analysis"]["joints"][i]
    spec = params.joint_controller
    assert a["stable"] and a["closed_loop_poles_abs_max"] < 1.0 and a["continuous_poles_real_max"] < 0.0
    # cascade ~ K_p w_v / (s^2 + w_v s + K_p w_v): its -3 dB frequency, analytic
    wn2, two_zeta_wn = spec.position_gain * spec.velocity_crossover, spec.velocity_crossover
    zeta = two_zeta_wn / (2.0 * math.sqrt(wn2))
    x = 1.0 - 2.0 * zeta ** 2
    bw_analytic = math.sqrt(wn2) * math.sqrt(x + math.sqrt(x * x + 1.0))
    assert a["bandwidth"] == pytest.approx(bw_analytic, rel=0.02)
    assert a["bandwidth_continuous"] == pytest.approx(a["bandwidth"], rel=0.01)
    # velocity loop ~ w_v / s with a ZOH: crossover w_v, phase margin 90 deg - w_v dt / 2
    v = a["velocity_loop"]
    assert v["gain_crossover"] == pytest.approx(spec.velocity_crossover, rel=0.01)
    assert v["phase_margin_deg"] == pytest.approx(90.0 - math.degrees(spec.velocity_crossover * 1e-3 / 2.0), abs=1.0)
    assert v["gain_margin_db"] > 12.0 and a["input_loop"]["gain_margin_db"] > 12.0
    assert a["input_loop"]["phase_margin_deg"] > 60.0


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_continuous_velocity_loop_margins_with_stability_margins(params):
    gains = design.joint_controller_gains(params.joints[0], params.joint_controller)
    gm, pm, _, _, wgc, _ = ct.stability_margins(design.joint_loop_gain(params.joints[0], gains, None, "velocity"))
    assert pm > 89.0 and wgc == pytest.approx(params.joint_controller.velocity_crossover, rel=0.01)


def test_jaw_current_loop_stable_with_margins(design_dict, params):
    a = design_dict["analysis"]["jaw"]
    for mode in ("locked", "free", "contact"):
        assert a[mode]["stable"], mode
        assert a[mode]["phase_margin_deg"] > 60.0 and a[mode]["gain_margin_db"] > 6.0, mode
    # locked rotor: I/V ~ 1/R, integral-dominated PI -> crossover ~ Ki / R = w_i
    assert a["locked"]["gain_crossover"] == pytest.approx(params.jaw_controller.current_crossover, rel=0.05)
    assert a["bandwidth"] > params.jaw_controller.current_crossover


# --------------------------------------------------------------------------- run time vs python-control

def test_runtime_open_loop_matches_forced_response_constant_inputs(weightless, weightless_design):
    """Friction off: joints under constant voltage and constant load torque M_z, vs continuous LTI."""
    plant = DriveTrainPlant(weightless_design, **LINEAR)
    plant.set_equilibrium([0.0, 0.0, 0.0])
    m_z, volts, n = 7.0, (3.0, -2.0, 1.5), 300
    rows = [plant.step_voltages(volts, 0.0, (0.0, 0.0, m_z)) for _ in range(n)]
    t = np.arange(n + 1) * plant.dt
    for i, joint in enumerate(weightless.joints):
        u = np.vstack([np.full_like(t, volts[i]), np.full_like(t, -m_z)])
        ref = ct.forced_response(design.joint_state_space(joint), t, u).outputs
        got = np.array([[r.current[i], r.qd[i], r.q[i]] for r in rows]).T
        assert np.max(np.abs(got - ref[:, 1:])) < 1e-9
        assert np.max(np.abs(ref[2, 1:])) > 1e-2  # it really moved


def test_runtime_open_loop_matches_discrete_forced_response_random_inputs(weightless, weightless_design):
    """Piecewise-constant random voltages: substeps of dt/4 compose to the ZOH model at dt."""
    rng = np.random.default_rng(7)
    plant = DriveTrainPlant(weightless_design, **LINEAR)
    plant.set_equilibrium([0.0, 0.0, 0.0])
    n = 400
    volts = rng.uniform(-10.0, 10.0, size=(n, 3))
    m_z = rng.uniform(-20.0, 20.0, size=n)
    rows = [plant.step_voltages(list(volts[k]), 0.0, (0.0, 0.0, m_z[k])) for k in range(n)]
    for i, joint in enumerate(weightless.joints):
        sys_d = design.discretise(design.joint_state_space(joint), plant.dt)
        u = np.vstack([volts[:, i], -m_z])
        ref = ct.forced_response(sys_d, np.arange(n) * plant.dt, u).states  # x_k, k = 0..n-1
        got = np.array([[r.current[i], r.qd[i], r.q[i]] for r in rows]).T  # x_{k+1}
        assert np.max(np.abs(got[:, :-1] - ref[:, 1:])) < 1e-9


def test_runtime_closed_loop_matches_python_control_loop(weightless, weightless_design):
    """Controller + plant (friction and limits off) vs control.interconnect closed loop at dt."""
    plant = DriveTrainPlant(weightless_design, **LINEAR)
    plant.set_equilibrium([0.0, 0.0, 0.0])
    n = 1500
    k = np.arange(n)
    q_ref = np.where(k >= 10, 0.02, 0.0)[:, None] * np.array([1.0, -0.5, 0.8])
    m_z = np.where(k >= 700, 15.0, 0.0)
    rows = [plant.step(list(q_ref[j]), 0.0, (0.0, 0.0, m_z[j])) for j in range(n)]
    for i, joint in enumerate(weightless.joints):
        gains = design.joint_controller_gains(joint, weightless.joint_controller)
        loop = design.joint_closed_loop(joint, gains, plant.dt)
        res = ct.forced_response(loop, k * plant.dt, np.vstack([q_ref[:, i], -m_z]))
        theta, w, current, volt = res.outputs
        got_q = np.array([r.q[i] for r in rows])
        got_v = np.array([r.voltage[i] for r in rows])
        assert np.max(np.abs(got_q[:-1] - theta[1:])) < 1e-9
        assert np.max(np.abs(got_v - volt)) < 1e-9
        assert abs(got_q[-1] - q_ref[-1, i]) < 1e-6  # integral action rejects the load step


# --------------------------------------------------------------------------- statics and friction

def test_arm_statics_paper_case_and_gravity(params):
    statics = ArmStatics(params.arm.link_lengths, (0.0,) * 3, (0.0,) * 3, 1025.0)
    assert statics.load_torque(PAPER_Q, PAPER_WRENCH) == pytest.approx(PAPER_TAU, abs=0.006)
    full = ArmStatics(params.arm.link_lengths, params.arm.link_masses, params.arm.link_volumes, 1025.0)
    # own weight, independently: w_i (x_ci - x_k), x at mid-link
    l, m, v = params.arm.link_lengths, params.arm.link_masses, params.arm.link_volumes
    w = [(mi - 1025.0 * vi) * 9.80665 for mi, vi in zip(m, v)]
    a = np.cumsum(PAPER_Q)
    xj = np.concatenate([[0.0], np.cumsum(np.array(l) * np.cos(a))])
    xc = xj[:-1] + 0.5 * np.array(l) * np.cos(a)
    tau_g = [sum(w[i] * (xc[i] - xj[k]) for i in range(k, 3)) for k in range(3)]
    assert full.gravity_torque(PAPER_Q) == pytest.approx(tau_g, rel=1e-12)
    assert sum(w) / 9.80665 == pytest.approx(5.19, abs=0.01)  # Bravo 7 in seawater
    # a single straight link about its joint: m l^2 / 3
    assert link_inertia_about_joints([0.5], [2.0], [0.3]) == pytest.approx([2.0 * 0.25 / 3.0])


def test_equilibrium_start_paper_case_holds_q_and_current(weightless, weightless_design):
    """Paper's case, weightless links: I = J^T F / (eta r k_t), unchanged, and q held."""
    plant = DriveTrainPlant(weightless_design)
    plant.set_equilibrium(PAPER_Q, PAPER_WRENCH)
    expected = [tau / torque_per_amp(j) for tau, j in zip(PAPER_TAU, weightless.joints)]
    band = [j.friction.tau_s / torque_per_amp(j) for j in weightless.joints]
    for _ in range(1000):
        out = plant.step(PAPER_Q, 0.0, PAPER_WRENCH)
    assert out.q == pytest.approx(PAPER_Q, abs=1e-12)
    assert all(out.stuck) and out.qd == (0.0, 0.0, 0.0)
    for got, exp, b in zip(out.current, expected, band):
        assert abs(got - exp) <= b
        assert got == pytest.approx(exp, abs=0.006 / 21.0)  # the paper's torques are rounded to 0.01 N.m
    assert expected[0] == pytest.approx(-2.36, abs=0.01)  # manipulators.md: 2.4 A at eta = 0.8


def test_equilibrium_start_with_self_weight(params, design_dict):
    plant = DriveTrainPlant(design_dict)
    plant.set_equilibrium(PAPER_Q, PAPER_WRENCH, squeeze_force=150.0)
    jy = independent_jacobian_y(PAPER_Q, params.arm.link_lengths)
    statics = ArmStatics(params.arm.link_lengths, params.arm.link_masses, params.arm.link_volumes, 1025.0)
    tau = [jy[k] * PAPER_WRENCH[1] + g for k, g in enumerate(statics.gravity_torque(PAPER_Q))]
    for _ in range(500):
        out = plant.step(PAPER_Q, 150.0, PAPER_WRENCH)
    assert out.q == pytest.approx(PAPER_Q, abs=1e-12)
    assert out.load_torque == pytest.approx(tau, rel=1e-12)
    assert out.current == pytest.approx([t / torque_per_amp(j) for t, j in zip(tau, params.joints)], rel=1e-9)
    assert out.squeeze_force == pytest.approx(150.0, rel=1e-12)


def test_load_step_settles_inside_the_stick_band(weightless, weightless_design):
    """The arm at rest unloaded, the paper's 100 N appears: joints slip, the loop recovers and re-sticks."""
    plant = DriveTrainPlant(weightless_design)
    plant.set_equilibrium(PAPER_Q)
    rows = [plant.step(PAPER_Q, 0.0, PAPER_WRENCH) for _ in range(3000)]
    out = rows[-1]
    assert not all(rows[5].stuck)  # the step did break the joints away
    assert all(out.stuck)
    assert out.q == pytest.approx(PAPER_Q, abs=2e-3)
    for got, tau, j in zip(out.current, PAPER_TAU, weightless.joints):
        assert abs(got - tau / torque_per_amp(j)) <= j.friction.tau_s / torque_per_amp(j) + 1e-3


def test_break_away_needs_tau_s_not_tau_c(weightless, weightless_design):
    """Stiction richer than the estimator's Coulomb model: tau_c < load < tau_s holds, > tau_s moves."""
    tau_c, tau_s = weightless.joints[0].friction.tau_c, weightless.joints[0].friction.tau_s
    for m_z, moves in ((0.5 * (tau_c + tau_s), False), (tau_s - 0.01, False), (tau_s + 0.5, True)):
        plant = DriveTrainPlant(weightless_design)
        plant.set_equilibrium([0.0, 0.0, 0.0])
        for _ in range(100):  # motor terminals at 0 V: the joint is braked only by back-EMF
            out = plant.step_voltages((0.0, 0.0, 0.0), 0.0, (0.0, 0.0, m_z))
        assert (out.q[0] < -1e-5) is moves
        assert out.stuck[0] is not moves


@pytest.mark.parametrize("speed", [0.2, -0.2])
def test_constant_speed_current_includes_friction_and_power_flow(weightless, weightless_design, speed):
    """Joint 1 tracks a ramp at |qd| = 0.2 rad/s >> v_s against tau_load = M_z = 20 N.m.

    Raising (motoring): eta r k_t I = tau_load + tau_c + b_eq qd.
    Lowering (back-driven, I > 0 while qd < 0): r k_t I / eta = tau_load - tau_c + b_eq qd.
    """
    j = weightless.joints[0]
    m_z = 20.0
    plant = DriveTrainPlant(weightless_design)
    plant.set_equilibrium([0.0, 0.0, 0.0], (0.0, 0.0, m_z))
    for k in range(1500):
        out = plant.step([speed * k * plant.dt, 0.0, 0.0], 0.0, (0.0, 0.0, m_z))
    assert out.qd[0] == pytest.approx(speed, rel=1e-6)
    r, k_t, eta = j.gear.r, j.motor.k_t, j.gear.eta
    if speed > 0:
        expected = (m_z + j.friction.tau_c + b_eq(j) * speed) / (eta * r * k_t)
    else:
        expected = eta * (m_z - j.friction.tau_c + b_eq(j) * speed) / (r * k_t)
    assert out.current[0] == pytest.approx(expected, rel=1e-6)
    assert out.current[1] == pytest.approx(m_z / torque_per_amp(weightless.joints[1]), rel=1e-12)


def test_stop_after_lowering_holds_inside_the_gear_band(weightless, weightless_design):
    """Lowered (back-driven) then stopped: the joint sticks at a current below the eta-only band.

    At rest the gear can carry any torque between eta r k_t I and r k_t I / eta, so holding
    needs |e r k_t I - tau_load| <= tau_s for some e in [eta, 1/eta]; with e = eta alone a
    back-driven joint could never come to rest.
    """
    j = weightless.joints[0]
    m_z, r, k_t, eta, tau_s = 20.0, j.gear.r, j.motor.k_t, j.gear.eta, j.friction.tau_s
    plant = DriveTrainPlant(weightless_design)
    plant.set_equilibrium([0.0, 0.0, 0.0], (0.0, 0.0, m_z))
    for k in range(2000):
        out = plant.step([-0.2 * min(k, 500) * plant.dt, 0.0, 0.0], 0.0, (0.0, 0.0, m_z))
    assert out.stuck[0] and out.q[0] == pytest.approx(-0.1, abs=1e-3)
    i_low, i_high = eta * (m_z - tau_s) / (r * k_t), (m_z + tau_s) / (eta * r * k_t)
    assert i_low - 1e-6 <= out.current[0] <= i_high + 1e-6
    assert out.current[0] < (m_z - tau_s) / (eta * r * k_t)  # outside the eta-only stick band


def test_move_then_rest_without_chattering(design_dict):
    plant = DriveTrainPlant(design_dict)
    plant.set_equilibrium(PAPER_Q, PAPER_WRENCH)
    target = [PAPER_Q[0] + 0.05, PAPER_Q[1] - 0.05, PAPER_Q[2] + 0.02]
    rows = [plant.step(target, 0.0, PAPER_WRENCH) for _ in range(2500)]
    assert rows[-1].q == pytest.approx(target, abs=1e-4)
    tail = rows[-1500:]
    assert all(all(r.stuck) for r in tail)
    for i in range(3):
        currents = [r.current[i] for r in tail]
        assert max(currents) - min(currents) < 1e-3


def test_jaw_squeeze_equilibrium_and_current(params, design_dict):
    plant = DriveTrainPlant(design_dict)
    plant.set_equilibrium(PAPER_Q, (0.0, 0.0, 0.0), squeeze_force=150.0)
    for _ in range(500):
        out = plant.step(PAPER_Q, 150.0, (0.0, 0.0, 0.0))
    jaw, spec = params.jaw, params.jaw_controller
    chain = jaw.G * jaw.gear.eta * jaw.gear.r * jaw.motor.k_t  # F_g per ampere [N/A]
    assert out.squeeze_force == pytest.approx(150.0, rel=1e-12) and out.jaw_stuck
    assert out.current_jaw == pytest.approx((150.0 + jaw.G * spec.friction_feedforward) / chain, rel=1e-9)
    assert out.jaw_position == pytest.approx(150.0 / jaw.contact_stiffness, rel=1e-12)


def test_jaw_closes_on_sample_and_holds(params, design_dict):
    plant = DriveTrainPlant(design_dict)
    plant.set_equilibrium(PAPER_Q)
    assert plant.outputs().squeeze_force == 0.0
    rows = [plant.step(PAPER_Q, 150.0, (0.0, 0.0, 0.0)) for _ in range(1500)]
    out = rows[-1]
    jaw = params.jaw
    assert out.jaw_stuck and out.jaw_position > jaw.x_contact
    # comes to rest between "stopped early by the Stribeck peak" and a modest impact overshoot
    assert 150.0 - jaw.G * (jaw.friction.tau_s - jaw.friction.tau_c) < out.squeeze_force < 1.25 * 150.0
    assert abs(max(r.voltage_jaw for r in rows)) <= params.jaw_controller.V_max + 1e-12
    assert rows[-1] == plant.outputs()


def test_step_is_deterministic(design_dict):
    def run():
        plant = DriveTrainPlant(design_dict)
        plant.set_equilibrium(PAPER_Q)
        return [plant.step([PAPER_Q[0] + 0.01 * math.sin(k * 0.01), PAPER_Q[1], PAPER_Q[2]], 120.0,
                           (3.0, -40.0 - 0.01 * k, 0.0)) for k in range(800)]

    assert run() == run()
