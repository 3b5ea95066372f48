"""Parameters of the plant (drive trains, arm, jaw, controllers) with Bravo-class defaults.

Stdlib only. Every value has its unit and its source: "datasheet" = Reach Bravo 7 "Kinematic and
Dynamic Properties" table as summarised in ``/work/shared/reference/manipulators.md``;
"paper" = the grip-force paper; "assumption" = chosen here, with the reason.

Planar joints 1, 2, 3 of the paper's 3R arm are taken as Bravo actuators 2, 3, 4 (k_t 0.222,
0.215, 0.215 N.m/A, as the estimator's defaults); the jaw is Bravo actuator 7.

=====================  ==============================  ============  =====================================
quantity               default (joint 1 / 2 / 3)        unit          source
=====================  ==============================  ============  =====================================
R  armature resistance 1.0 / 2.3 / 2.3                  ohm           datasheet (act. 2 unit flagged suspect)
L  armature inductance 43.2e-6 / 64.8e-6 / 64.8e-6      H             datasheet value, read as uH (unit suspect)
k_t torque constant    0.222 / 0.215 / 0.215            N.m/A         datasheet
k_e back-EMF constant  0.181 / 0.176 / 0.176            V.s/rad       datasheet k_v
J_m rotor inertia      2.0e-5                           kg.m2         assumption (frameless BLDC of this k_t)
b_m rotor viscous loss 1.0e-5                           N.m.s/rad     assumption (r^2 b_m = 0.144 at joint)
r  gear ratio          120                              1             datasheet
eta gear efficiency    0.8                              1             assumption (brief; Alpha eta_max 0.86)
tau_c Coulomb          9.48                             N.m (joint)   datasheet 79 N.mm input friction x 120
tau_s break-away       1.2 tau_c = 11.376               N.m (joint)   assumption (stick > slide)
v_s Stribeck speed     0.01                             rad/s         assumption
delta Stribeck exp.    2                                1             assumption (Gaussian Stribeck curve)
v_stick stick band     1e-4                             rad/s         assumption (numerical, Karnopp band)
b_v joint viscous      0.5                              N.m.s/rad     assumption (= estimator's b)
J_load link inertia    0.848 / 0.223 / 0.0223           kg.m2         assumption: uniform links about each
                                                                      joint at the paper pose, no added mass
V_max supply           24                               V             assumption (24 V class supply)
link length l          0.20 / 0.18 / 0.156              m             paper (text after Eq. 28)
link mass m            4.6 / 3.6 / 2.75 (sum 10.95)     kg            assumption split of datasheet 10.95 kg
link volume V          2.36e-3 / 1.85e-3 / 1.41e-3      m3            assumption split of datasheet 5.62 L
rho_water              1025                             kg/m3         seawater
jaw R / L              5.9 / 147e-6                     ohm / H       datasheet act. 7 (L read as uH)
jaw k_t / k_e          0.209 / 0.171                    N.m/A, V.s/rad datasheet act. 7
jaw J_m / b_m          1.0e-5 / 1.0e-6                  kg.m2, N.m.s/rad assumption
jaw r / eta            39.27 / 0.7                      1             datasheet / assumption
jaw G                  12.0                             1/m           assumption (83 mm equivalent lever)
jaw tau_c              0.079 x 39.27 = 3.102            N.m (output)  datasheet 79 N.mm input friction
jaw tau_s / v_s / b_v  1.2 tau_c / 0.05 / 0.05          N.m, rad/s, N.m.s/rad  assumption
jaw J_load             1.0e-4                           kg.m2 (output) assumption (screw + fingers)
contact k_c / c_c      2.0e4 / 100                      N/m, N.s/m    assumption (compliant sample + pads)
=====================  ==============================  ============  =====================================

Note on the jaw: with the datasheet friction, the suggested G_jaw and r_jaw, the jaw's Coulomb
friction is G tau_c = 37 N of squeeze-force equivalent (19 % of a 200 N squeeze, which needs about
2.9 A). With G = 2 pi / 0.1 it would be 195 N, as large as the squeeze itself; r_jaw = 39.27 also
equals 2 pi / 0.16, so the datasheet "ratio" may already contain a lead: calibrate G_jaw.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace

from .arm_statics import link_inertia_about_joints

PAPER_LINK_LENGTHS = (0.20, 0.18, 0.156)
"""l_1, l_2, l_3 [m] (paper, text after Eq. 28)."""

PAPER_POSE_DEG = (30.0, -45.0, 20.0)
"""q_1, q_2, q_3 [deg] of the paper's worked case (Eq. 29)."""

SEAWATER_DENSITY = 1025.0
"""rho [kg/m3]."""


@dataclass(frozen=True)
class MotorParams:
    """Brushless DC motor, dq-equivalent DC model: L dI/dt = V - R I - k_e w_m; tau_m = k_t I (Eq. 8)."""

    R: float
    """Armature (phase-equivalent) resistance [ohm]."""
    L: float
    """Armature inductance [H]."""
    k_t: float
    """Torque constant [N.m/A] (Eq. 8)."""
    k_e: float
    """Back-EMF constant [V.s/rad]."""
    J_m: float
    """Rotor inertia [kg.m2] (motor side)."""
    b_m: float
    """Rotor viscous loss [N.m.s/rad] (motor side)."""


@dataclass(frozen=True)
class GearParams:
    """Gearbox: joint speed = motor speed / r; torque eta r tau_m motoring, r tau_m / eta back-driven (Eq. 9)."""

    r: float
    """Gear ratio [1] (Eq. 9)."""
    eta: float
    """Efficiency [1], 0 < eta <= 1 (Eq. 9)."""


@dataclass(frozen=True)
class FrictionParams:
    """Output-side friction: stick at standstill up to tau_s; sliding tau_c + Stribeck + viscous.

    Sliding: tau_f = sign(w) (tau_c + (tau_s - tau_c) exp(-(|w| / v_s)^delta)) + b_v w (the
    richer plant counterpart of the estimator's tau_f of Eq. (10)).
    """

    tau_c: float
    """Coulomb (sliding) friction torque [N.m]."""
    tau_s: float
    """Static (break-away) friction torque [N.m], >= tau_c."""
    v_s: float
    """Stribeck velocity [rad/s]."""
    delta: float
    """Stribeck exponent [1]."""
    b_v: float
    """Viscous coefficient [N.m.s/rad] (linear, part of the state-space model)."""
    v_stick: float = 1.0e-4
    """Standstill band [rad/s]: a sliding axis slower than this sticks if |tau_net| <= tau_s
    (Karnopp); numerical, far below v_s."""

    def __post_init__(self):
        if self.tau_s < self.tau_c:
            raise ValueError("break-away torque tau_s must be >= Coulomb torque tau_c")


@dataclass(frozen=True)
class JointParams:
    """One revolute joint's drive train: motor, gearbox, friction, reflected load inertia."""

    motor: MotorParams
    gear: GearParams
    friction: FrictionParams
    J_load: float
    """Joint-side inertia of the links it carries [kg.m2] (constant, configuration-independent)."""


@dataclass(frozen=True)
class JawParams:
    """Jaw drive: motor + gear + screw/linkage; F_g = G eta r k_t I at standstill, motoring."""

    motor: MotorParams
    gear: GearParams
    friction: FrictionParams
    """Friction at the drive output (screw side of the gearbox) [N.m]."""
    G: float
    """Jaw force per unit drive-output torque [1/m] (2 pi / lead for a lead screw)."""
    J_load: float
    """Drive-output-side inertia of screw and fingers [kg.m2]."""
    contact_stiffness: float
    """Sample + pad contact stiffness k_c [N/m] (squeeze per closure beyond first contact)."""
    contact_damping: float
    """Contact damping c_c [N.s/m]."""
    x_contact: float = 0.0
    """Jaw closure x [m] at first contact (x grows when closing)."""
    x_open: float = -0.005
    """Jaw closure x [m] at the default start (open, 5 mm before contact)."""


@dataclass(frozen=True)
class ArmParams:
    """The planar 3R arm: geometry and hydrostatics of its links (centres at mid-link)."""

    link_lengths: tuple = PAPER_LINK_LENGTHS
    """l_i [m] (paper)."""
    link_masses: tuple = (4.6, 3.6, 2.75)
    """m_i [kg] (assumption: split of the Bravo 7 in-air mass 10.95 kg)."""
    link_volumes: tuple = (2.36e-3, 1.85e-3, 1.41e-3)
    """V_i [m3] displaced (assumption: split of the Bravo 7 volume 5.62 L)."""
    rho_water: float = SEAWATER_DENSITY
    """Water density [kg/m3]."""


@dataclass(frozen=True)
class JointControllerSpec:
    """Cascade per joint: position P -> velocity PI -> motor voltage, sampled at the step dt.

    qd_ref = clamp(K_p (q_ref - q), +-qd_limit); V = clamp(PI(qd_ref - qd), +-V_max). The PI
    zero cancels the drive's mechanical pole 1/tau_m of G_v = qd / V ~ K_v / (tau_m s + 1):
    Kp_v = w_v tau_m / K_v, Ki_v = w_v / K_v, so the velocity loop is ~ w_v / s (``design``).
    """

    velocity_crossover: float = 2.0 * math.pi * 20.0
    """Target velocity-loop crossover w_v [rad/s] (assumption: 20 Hz, 1/50 of the 1 kHz rate)."""
    position_gain: float = 2.0 * math.pi * 3.0
    """Position loop gain K_p [1/s] (assumption: about w_v / 7)."""
    qd_limit: float = 0.5
    """Velocity command limit [rad/s] (assumption)."""
    V_max: float = 24.0
    """Motor voltage limit [V] (assumption: 24 V supply)."""


@dataclass(frozen=True)
class JawControllerSpec:
    """Squeeze-force setpoint -> current command -> current PI -> jaw motor voltage.

    I_ref = (F_ref / G + sign(F_ref) tau_ff) / (eta r k_t) - D w; F_ref > 0 closes, < 0 opens;
    D [A.s/rad] damps the jaw-on-sample mode (designed for ``contact_damping_ratio``). PI on the
    current error: Ki = w_i R, Kp = proportional_fraction R (the locked-rotor plant I / V is
    ~ 1 / R with one sample of delay, so Kp < R is needed for gain margin).
    """

    current_crossover: float = 2.0 * math.pi * 50.0
    """Target current-loop crossover w_i [rad/s] (assumption)."""
    proportional_fraction: float = 0.25
    """Kp / R [1] (assumption)."""
    contact_damping_ratio: float = 0.7
    """Damping ratio [1] of the jaw-on-sample mode with the velocity damping D (assumption)."""
    friction_feedforward: float = 0.079 * 39.27
    """tau_ff [N.m] drive-output friction feed-forward (controller's nominal Coulomb, datasheet)."""
    V_max: float = 24.0
    """Jaw motor voltage limit [V] (assumption)."""


@dataclass(frozen=True)
class DriveTrainParams:
    """Everything the plant needs."""

    joints: tuple
    """JointParams for joints 1..3."""
    jaw: JawParams
    arm: ArmParams = field(default_factory=ArmParams)
    joint_controller: JointControllerSpec = field(default_factory=JointControllerSpec)
    jaw_controller: JawControllerSpec = field(default_factory=JawControllerSpec)

    def as_dict(self) -> dict:
        """Plain nested dict (JSON-able) of all parameters."""
        return asdict(self)

    def without_link_weights(self) -> "DriveTrainParams":
        """Same plant with massless, volume-less links (the paper's case: tau_g = 0)."""
        n = len(self.arm.link_lengths)
        return replace(self, arm=replace(self.arm, link_masses=(0.0,) * n, link_volumes=(0.0,) * n))


def bravo_joint_friction(r: float = 120.0) -> FrictionParams:
    """Bravo joint friction: tau_c = 79 N.mm x r (datasheet), tau_s = 1.2 tau_c (assumption)."""
    tau_c = 0.079 * r
    return FrictionParams(tau_c=tau_c, tau_s=1.2 * tau_c, v_s=0.01, delta=2.0, b_v=0.5)


def bravo_defaults() -> DriveTrainParams:
    """Bravo-class defaults (see the module table)."""
    arm = ArmParams()
    pose = [math.radians(a) for a in PAPER_POSE_DEG]
    inertia = link_inertia_about_joints(arm.link_lengths, arm.link_masses, pose)
    gear = GearParams(r=120.0, eta=0.8)
    motors = (
        MotorParams(R=1.0, L=43.2e-6, k_t=0.222, k_e=0.181, J_m=2.0e-5, b_m=1.0e-5),
        MotorParams(R=2.3, L=64.8e-6, k_t=0.215, k_e=0.176, J_m=2.0e-5, b_m=1.0e-5),
        MotorParams(R=2.3, L=64.8e-6, k_t=0.215, k_e=0.176, J_m=2.0e-5, b_m=1.0e-5),
    )
    joints = tuple(
        JointParams(motor=m, gear=gear, friction=bravo_joint_friction(gear.r), J_load=j)
        for m, j in zip(motors, inertia)
    )
    jaw_tau_c = 0.079 * 39.27
    jaw = JawParams(
        motor=MotorParams(R=5.9, L=147e-6, k_t=0.209, k_e=0.171, J_m=1.0e-5, b_m=1.0e-6),
        gear=GearParams(r=39.27, eta=0.7),
        friction=FrictionParams(tau_c=jaw_tau_c, tau_s=1.2 * jaw_tau_c, v_s=0.05, delta=2.0, b_v=0.05),
        G=12.0,
        J_load=1.0e-4,
        contact_stiffness=2.0e4,
        contact_damping=100.0,
    )
    return DriveTrainParams(joints=joints, jaw=jaw, arm=arm)


def params_from_dict(data: dict) -> DriveTrainParams:
    """Inverse of :meth:`DriveTrainParams.as_dict`."""

    def friction(d):
        return FrictionParams(**d)

    def joint(d):
        return JointParams(motor=MotorParams(**d["motor"]), gear=GearParams(**d["gear"]),
                           friction=friction(d["friction"]), J_load=d["J_load"])

    jaw = dict(data["jaw"])
    jaw_params = JawParams(motor=MotorParams(**jaw.pop("motor")), gear=GearParams(**jaw.pop("gear")),
                           friction=friction(jaw.pop("friction")), **jaw)
    arm = {k: tuple(v) if isinstance(v, list) else v for k, v in data["arm"].items()}
    return DriveTrainParams(
        joints=tuple(joint(j) for j in data["joints"]),
        jaw=jaw_params,
        arm=ArmParams(**arm),
        joint_controller=JointControllerSpec(**data["joint_controller"]),
        jaw_controller=JawControllerSpec(**data["jaw_controller"]),
    )
