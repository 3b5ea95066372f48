"""The estimator FMU's variable table (interface contract) and its mapping to the core.

Defaults are Bravo-class (Reach Bravo 7 datasheet, see shared/reference/manipulators.md)
where the paper gives none; the paper's own values (link lengths, mu = 0.5) are kept.
"""

from __future__ import annotations

from . import arm_config
from .estimator import EstimatorParameters, compiled_estimate
from .fmi_variables import Variable, gather, indexed

N = arm_config.N_JOINTS
SIGN_CONVENTION = (
    "F is the wrench the end-effector exerts on the environment: tau_eff = J(q)^T F (Eq. 5)"
)


def _real(name, causality, unit, description, start=0.0, **kw) -> Variable:
    return Variable(name=name, causality=causality, type="Real", unit=unit,
                    description=description, start=start, **kw)


def _inputs() -> list[Variable]:
    return [
        *indexed("q", N, causality="input", type="Real", unit="rad", start=0.0, group="angular_displacement",
                 description="Joint {i} angle relative to the previous link (the base for joint 1), counter-clockwise positive"),
        *indexed("qd", N, causality="input", type="Real", unit="rad/s", start=0.0, group="angular_velocity",
                 description="Joint {i} angular velocity"),
        *indexed("I", N, causality="input", type="Real", unit="A", start=0.0, group="current",
                 description="Motor {i} current (q-axis / torque-producing)"),
        _real("I_jaw", "input", "A", "Jaw (gripper) motor current", group="current"),
    ]


def _parameters() -> list[Variable]:
    per_joint = dict(causality="parameter", type="Real")
    return [
        *arm_config.arm_parameters(),
        *indexed("k_t", N, unit="N.m/A", min=1e-9, max=100.0, start=(0.222, 0.215, 0.215), **per_joint,
                 description="Motor {i} torque constant, Eq. (8) (Bravo 7 datasheet)"),
        *indexed("r", N, unit="1", min=1e-9, max=1e6, start=120.0, **per_joint,
                 description="Joint {i} gear ratio, Eq. (9) (Bravo 7 datasheet: 120)"),
        *indexed("eta", N, unit="1", min=1e-3, max=1.0, start=0.8, **per_joint,
                 description="Joint {i} gearbox efficiency, 0 < eta <= 1, Eq. (9); motoring eta, back-driven 1/eta"),
        *indexed("tau_c", N, unit="N.m", min=0.0, max=1e4, start=9.48, **per_joint,
                 description="Joint {i} Coulomb friction while moving, Eq. (10) (Bravo 7: 79 N.mm input x 120)"),
        *indexed("tau_s", N, unit="N.m", min=0.0, max=1e4, start=9.48, **per_joint,
                 description="Joint {i} static friction band half-width at standstill (>= tau_c in a real joint)"),
        *indexed("b", N, unit="N.m.s/rad", min=0.0, max=1e4, start=0.5, **per_joint,
                 description="Joint {i} viscous friction coefficient, Eq. (10) (assumption)"),
        *indexed("I_max", N, unit="A", min=1e-6, max=1e4, start=6.0, **per_joint,
                 description="Motor {i} current sensor full scale; beyond 10 I_max a reading is rejected (assumption)"),
        _real("I_jaw_max", "parameter", "A", "Jaw current sensor full scale (assumption)", 6.0, min=1e-6, max=1e4),
        _real("qd_standstill", "parameter", "rad/s", "Joint speed below which a joint counts as at standstill",
              0.005, min=0.0, max=10.0),
        _real("qd_max", "parameter", "rad/s", "Joint speed beyond which a reading is rejected as absurd",
              10.0, min=1e-6, max=1e4),
        _real("mu", "parameter", "1", "Finger-object friction coefficient, Eq. (12) (paper: 0.5)",
              0.5, min=1e-6, max=10.0, variability="tunable"),
        _real("safety_factor", "parameter", "1", "Safety factor on the no-slip condition, Eq. (18) (1 = paper)",
              1.0, min=1e-6, max=100.0, variability="tunable"),
        _real("k_t_jaw", "parameter", "N.m/A", "Jaw motor torque constant (Bravo 7 axis 7 datasheet)",
              0.209, min=1e-9, max=100.0),
        _real("r_jaw", "parameter", "1", "Jaw gear ratio (Bravo 7 axis 7 datasheet: 39.27)", 39.27, min=1e-9, max=1e6),
        _real("eta_jaw", "parameter", "1", "Jaw drive efficiency, 0 < eta_jaw <= 1 (assumption)", 0.7,
              min=1e-3, max=1.0),
        _real("G_jaw", "parameter", "1/m", "Jaw force per unit drive-output torque, 2 pi / lead for a lead screw "
              "(assumption: 83 mm equivalent lever)", 12.0, min=1e-9, max=1e6),
        _real("tau_c_jaw", "parameter", "N.m", "Jaw drive Coulomb friction at its output, held by the closed "
              "jaw (0: bare chain; Bravo 7: 79 N.mm input x 39.27 = 3.10)", 0.0, min=0.0, max=1e4),
        _real("n1_x", "parameter", "1", "Finger 1 contact normal, tool-frame x component, Eq. (13)", 0.0,
              min=-1.0, max=1.0),
        _real("n1_y", "parameter", "1", "Finger 1 contact normal, tool-frame y component, Eq. (13)", 1.0,
              min=-1.0, max=1.0),
        _real("n2_x", "parameter", "1", "Finger 2 contact normal, tool-frame x component, Eq. (13)", 0.0,
              min=-1.0, max=1.0),
        _real("n2_y", "parameter", "1", "Finger 2 contact normal, tool-frame y component, Eq. (13)", -1.0,
              min=-1.0, max=1.0),
        *indexed("m_link", N, unit="kg", min=0.0, max=1e3, start=0.0, **per_joint,
                 description="Mass of link {i} for self-weight compensation (0 = off, the paper's case)"),
        *indexed("V_link", N, unit="m3", min=0.0, max=10.0, start=0.0, **per_joint,
                 description="Displaced volume of link {i} for buoyancy compensation"),
        _real("rho_water", "parameter", "kg/m3", "Water density for buoyancy (seawater 1025)", 1025.0,
              min=0.0, max=2000.0),
        Variable("friction_memory", "parameter", "Boolean",
                 "true: at standstill keep the Coulomb friction of each joint's last motion in the point "
                 "estimate (a stopped joint still holds it); false: tau_f = 0 at standstill, the paper's case",
                 False),
        Variable("estimate_moment", "parameter", "Boolean",
                 "true: estimate M_z with the full 3x3 Jacobian; false: assume M_z = 0, least squares on the "
                 "2x3 force Jacobian (the paper's case)", False),
        _real("sigma_threshold", "parameter", "m", "Smallest singular value of J below which damping starts",
              0.01, min=1e-9, max=10.0),
        _real("damping_max", "parameter", "m", "Damping factor lambda at an exact singularity", 0.01,
              min=1e-9, max=10.0),
        Variable("freeze_steps", "parameter", "Integer",
                 "Steps without a single-bit change in a current reading before SENSOR_FROZEN is set (0 = off)",
                 0, min=0, max=1_000_000_000),
    ]


def _outputs() -> list[Variable]:
    out = dict(causality="output", type="Real")
    return [
        *indexed("tau", N, unit="N.m", start=0.0, group="torque", **out,
                 description="Joint {i} torque from the motor current, Eqs. (8)-(9)"),
        *indexed("tau_eff", N, unit="N.m", start=0.0, group="torque", **out,
                 description="Joint {i} effective torque after friction, Eq. (10)"),
        _real("F_x", "output", "N", f"Estimated end-effector force, x (horizontal), Eq. (7); {SIGN_CONVENTION}",
              group="force"),
        _real("F_y", "output", "N", f"Estimated end-effector force, y (up), Eq. (7); {SIGN_CONVENTION}",
              group="force"),
        _real("M_z", "output", "N.m", "Estimated end-effector moment about z (0 unless estimate_moment)",
              group="torque"),
        _real("W", "output", "N", "Estimated external load |(F_x, F_y)|, Eq. (12)", group="force"),
        _real("W_min", "output", "N", "Lower bound of the load over the static friction band", group="force"),
        _real("W_max", "output", "N", "Upper bound of the load over the static friction band", group="force"),
        _real("F_g_required", "output", "N", "Required grip force safety_factor W / mu, Eqs. (12), (18)",
              group="force"),
        _real("F_g", "output", "N", "Squeeze (grip) force from the jaw motor current", group="force"),
        _real("F_n1", "output", "N", "Arm force projected on finger 1 normal, Eq. (13)", group="force"),
        _real("F_n2", "output", "N", "Arm force projected on finger 2 normal, Eq. (13)", group="force"),
        _real("F_n_sum", "output", "N", "F_n1 + F_n2, Eq. (15); zero for opposing normals: the squeeze is "
              "internal and invisible to the arm", group="force"),
        _real("slip_margin", "output", "1", "mu F_g / W: friction available over load (capped at 1000)"),
        Variable("grip_secure", "output", "Boolean", "slip_margin >= safety_factor", False),
        _real("manipulability", "output", "m2", "Yoshikawa manipulability sqrt(det(Jp Jp^T)) of the 2x3 "
              "positional Jacobian"),
        _real("sigma_min", "output", "m", "Smallest singular value of the Jacobian used for Eq. (7)"),
        Variable("status", "output", "Integer", "Status flags: 0 ok, 1 near-singular (damped), 2 invalid "
                 "input, 4 invalid parameter, 8 current saturated, 16 sensor frozen, 32 step size changed", 0),
    ]


def estimator_variables() -> list[Variable]:
    """Inputs, parameters, outputs of GripForceEstimator, in value-reference order."""
    return _inputs() + _parameters() + _outputs()


def estimator_parameters(values: dict) -> EstimatorParameters:
    """Core parameters from FMU variable values keyed by name."""
    from .kinematics import link_net_weights

    masses, volumes = gather(values, "m_link", N), gather(values, "V_link", N)
    return EstimatorParameters(
        k_t=gather(values, "k_t", N), r=gather(values, "r", N), eta=gather(values, "eta", N),
        tau_c=gather(values, "tau_c", N), tau_s=gather(values, "tau_s", N), b=gather(values, "b", N),
        qd_standstill=values["qd_standstill"], I_max=gather(values, "I_max", N), I_jaw_max=values["I_jaw_max"],
        mu=values["mu"], safety_factor=values["safety_factor"],
        k_t_jaw=values["k_t_jaw"], r_jaw=values["r_jaw"], eta_jaw=values["eta_jaw"], G_jaw=values["G_jaw"],
        tau_c_jaw=values["tau_c_jaw"],
        n1=(values["n1_x"], values["n1_y"]), n2=(values["n2_x"], values["n2_y"]),
        link_net_weights=link_net_weights(masses, volumes, values["rho_water"]),
        estimate_moment=values["estimate_moment"], friction_memory=values["friction_memory"],
        sigma_threshold=values["sigma_threshold"], damping_max=values["damping_max"],
    )


def default_values() -> dict:
    return {v.name: v.start for v in estimator_variables()}


def output_names() -> tuple[str, ...]:
    """The FMU's outputs in value-reference order: what its traced estimate returns."""
    return tuple(v.name for v in _outputs())


def arm_geometry() -> tuple:
    """(arm factory, names of the geometry parameters): the arm ``compile_estimate`` traces."""
    return arm_config.make_arm, tuple(v.name for v in arm_config.arm_parameters())


def traced_estimate(values: dict):
    """The function the FMU steps with for these parameter values (memoised in the process):
    ``f(q, qd, I, I_jaw, parameters, last_direction, geometry)`` with
    ``parameters = estimator_parameters(values).vector()`` and ``geometry`` the arm parameters'
    values in ``arm_geometry()`` order. One function per parameter structure serves every
    geometry and parameter value, and the build translates exactly these functions to C."""
    p = estimator_parameters(values)
    factory, names = arm_geometry()
    return compiled_estimate(p, factory(values), output_names(), names, (factory, names))


def structure_examples() -> list[dict]:
    """One set of parameter values per parameter structure of the FMU (the switches
    estimate_moment and friction_memory, self-weight compensation off and on), defaults elsewhere."""
    examples = []
    for estimate_moment in (False, True):
        for friction_memory in (False, True):
            for link_mass in (0.0, 1.0):
                examples.append({**default_values(), "estimate_moment": estimate_moment,
                                 "friction_memory": friction_memory, "m_link[1]": link_mass})
    return examples
