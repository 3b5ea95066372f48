"""The description of a serial arm of revolute joints: geometry, link inertials, volumes, drive data.

Stdlib only: it ships inside every FMU as JSON (``resources/arm.json``) and is read by the
estimator's kinematics, the plant's statics and the offline tools alike. The build turns a
user's TOML + URDF into it (``arms.loader``); the paper's planar 3R is :func:`planar3r`.

Frames and conventions
----------------------
* ``joints[i]`` is driven joint q[i+1]. Its ``origin`` is the fixed transform from the frame of
  the previous driven joint (the base link's frame for the first) to this joint's frame, with
  every fixed joint between them merged in (URDF ``<origin xyz rpy>``: translate, then rotate by
  R = Rz(yaw) Ry(pitch) Rx(roll)). The joint rotates its frame by q about ``axis`` (a unit
  vector in its own frame). So, base link frame B, joint frames 1..n:

      T_B,i = T_B,i-1 . Origin_i . Rot(axis_i, q_i)

* ``links[i]`` is the rigid body that joint i moves, up to (not including) joint i+1: the
  URDF child link plus everything fixed to it, and also the bodies behind joints that are not
  driven (a jaw's fingers at their zero position), merged and expressed in joint i's frame:
  mass [kg], centre of mass ``com`` [m], inertia about the centre of mass [kg m2], displaced
  volume [m3] and centre of buoyancy ``cob`` [m].
* ``tool`` is the grasp point's frame in the last joint's frame (fixed). The estimator reports
  the force the tool exerts on the environment at its origin, in the base frame B.
* Gravity: the base link is fixed to the vehicle; the vehicle's attitude (roll, pitch from its
  IMU) gives the world-from-base rotation R = Ry(pitch) Rx(roll), and gravity in B is
  R^T (0, 0, -g). A planar arm moves in the x-y plane of B with y up and gravity along -y.

``kind`` is "spatial" (URDF arms) or "planar" (joints about z, links along their x axes with
lengths that are FMU parameters l[i], centres of mass and buoyancy at mid-link: the paper's
Fig. 1).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, replace
from typing import Optional, Sequence

SCHEMA = "gripforce.arm/1"

Vector = tuple[float, float, float]
Matrix = tuple[Vector, Vector, Vector]


class ArmDescriptionError(ValueError):
    """The arm description is not usable (message names the element and what would be right)."""


@dataclass(frozen=True)
class Origin:
    """A fixed transform: translation xyz [m], then rotation rpy [rad] (URDF convention)."""

    xyz: Vector = (0.0, 0.0, 0.0)
    rpy: Vector = (0.0, 0.0, 0.0)

    def rotation(self) -> Matrix:
        """R = Rz(yaw) Ry(pitch) Rx(roll) as nested tuples (row-major)."""
        return rpy_matrix(self.rpy)


@dataclass(frozen=True)
class Joint:
    """A driven revolute joint (see the module docstring for its frame)."""

    name: str
    origin: Origin
    axis: Vector
    """Unit rotation axis in the joint's own frame."""
    lower: Optional[float] = None
    """Lower position limit [rad] (None: continuous)."""
    upper: Optional[float] = None
    """Upper position limit [rad] (None: continuous)."""
    velocity_limit: Optional[float] = None
    """|qd| limit [rad/s], if the description gives one."""


@dataclass(frozen=True)
class Link:
    """The rigid body moved by one driven joint, in that joint's frame."""

    name: str
    mass: float = 0.0
    """[kg], in air."""
    com: Vector = (0.0, 0.0, 0.0)
    """Centre of mass [m]."""
    inertia: Matrix = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    """Inertia tensor about the centre of mass [kg m2]."""
    volume: float = 0.0
    """Displaced volume [m3] (buoyancy rho V g acts upwards at ``cob``)."""
    cob: Vector = (0.0, 0.0, 0.0)
    """Centre of buoyancy [m] (the centroid of the displaced volume)."""


@dataclass(frozen=True)
class Drive:
    """Datasheet drive data of one joint (defaults of the estimator's per-joint parameters)."""

    k_t: float
    """Motor torque constant [N.m/A], Eq. (8)."""
    r: float
    """Gear ratio [1], Eq. (9)."""
    eta: float
    """Gear efficiency [1], Eq. (9)."""
    tau_c: float
    """Coulomb friction at the joint [N.m], Eq. (10)."""
    tau_s: float
    """Break-away (static) friction at the joint [N.m], >= tau_c."""
    b: float
    """Viscous friction at the joint [N.m.s/rad], Eq. (10)."""
    J_r: float = 0.0
    """Reflected rotor inertia r^2 J_m [kg m2]."""
    I_max: float = 6.0
    """Current sensor full scale [A]."""
    R: Optional[float] = None
    """Winding resistance [ohm] (plant only)."""
    L: Optional[float] = None
    """Winding inductance [H] (plant only)."""
    k_e: Optional[float] = None
    """Back-EMF constant [V.s/rad] (plant only)."""


@dataclass(frozen=True)
class Jaw:
    """The gripper's drive: squeeze F_g = G (eta r k_t I - friction), Eqs. (8), (9)."""

    k_t: float
    """[N.m/A]"""
    r: float
    """[1]"""
    eta: float
    """[1]"""
    G: float
    """Squeeze force per unit drive-output torque [1/m] (2 pi / lead for a lead screw)."""
    tau_c: float
    """Coulomb friction at the drive output [N.m]."""
    tau_s: float
    """Break-away friction at the drive output [N.m], >= tau_c."""
    I_max: float = 6.0
    """Current sensor full scale [A]."""
    opening: Optional[float] = None
    """Maximum opening [m], if known."""


@dataclass(frozen=True)
class ArmDescription:
    name: str
    kind: str
    """"spatial" or "planar"."""
    joints: tuple[Joint, ...]
    links: tuple[Link, ...]
    tool: Origin
    drives: tuple[Drive, ...]
    jaw: Jaw
    base_link: str = "base_link"
    tool_link: str = "tool"
    link_lengths: tuple[float, ...] = ()
    """Planar arms only: default l[i] [m] (FMU parameters)."""
    sources: dict = field(default_factory=dict)
    """Where the figures come from (free text per item), for the documentation."""

    def __post_init__(self):
        check_description(self)

    @property
    def n_joints(self) -> int:
        return len(self.joints)

    @property
    def is_planar(self) -> bool:
        return self.kind == "planar"

    # --- JSON -----------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        data = asdict(self)
        data["schema"] = SCHEMA
        return data

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1, sort_keys=True)

    @classmethod
    def from_dict(cls, data: dict) -> "ArmDescription":
        data = dict(data)
        schema = data.pop("schema", SCHEMA)
        if schema != SCHEMA:
            raise ArmDescriptionError(f"arm description schema {schema!r}: this build reads {SCHEMA!r}")

        def origin(d):
            return Origin(tuple(d["xyz"]), tuple(d["rpy"]))

        def matrix(m):
            return tuple(tuple(float(x) for x in row) for row in m)

        return cls(
            name=data["name"], kind=data["kind"],
            joints=tuple(Joint(j["name"], origin(j["origin"]), tuple(j["axis"]), j.get("lower"), j.get("upper"),
                               j.get("velocity_limit")) for j in data["joints"]),
            links=tuple(Link(k["name"], k["mass"], tuple(k["com"]), matrix(k["inertia"]), k["volume"],
                             tuple(k["cob"])) for k in data["links"]),
            tool=origin(data["tool"]),
            drives=tuple(Drive(**d) for d in data["drives"]),
            jaw=Jaw(**data["jaw"]),
            base_link=data.get("base_link", "base_link"), tool_link=data.get("tool_link", "tool"),
            link_lengths=tuple(data.get("link_lengths", ())), sources=dict(data.get("sources", {})),
        )

    @classmethod
    def from_json(cls, text: str) -> "ArmDescription":
        return cls.from_dict(json.loads(text))

    def with_links(self, links: Sequence[Link]) -> "ArmDescription":
        return replace(self, links=tuple(links))


def rpy_matrix(rpy: Sequence[float]) -> Matrix:
    """Rz(yaw) Ry(pitch) Rx(roll) [1] for URDF rpy = (roll, pitch, yaw) [rad]."""
    roll, pitch, yaw = rpy
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return ((cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
            (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
            (-sp, cp * sr, cp * cr))


def _finite(values, what: str):
    for x in values:
        if not isinstance(x, (int, float)) or not math.isfinite(x):
            raise ArmDescriptionError(f"{what}: {list(values)!r} is not a list of finite numbers")


def check_inertial(link: Link) -> None:
    """Refuse a mass or inertia that is not physical (negative mass, an inertia tensor that is
    not symmetric positive semi-definite or breaks the triangle inequality)."""
    where = f"link {link.name!r}"
    if not (math.isfinite(link.mass) and link.mass >= 0.0):
        raise ArmDescriptionError(f"{where}: mass {link.mass!r} kg is not a finite number >= 0")
    if not (math.isfinite(link.volume) and link.volume >= 0.0):
        raise ArmDescriptionError(f"{where}: volume {link.volume!r} m3 is not a finite number >= 0")
    _finite(link.com, f"{where}: centre of mass")
    _finite(link.cob, f"{where}: centre of buoyancy")
    m = link.inertia
    for row in m:
        _finite(row, f"{where}: inertia row")
    scale = max(1e-12, max(abs(x) for row in m for x in row))
    for i in range(3):
        for j in range(i + 1, 3):
            if abs(m[i][j] - m[j][i]) > 1e-9 * scale:
                raise ArmDescriptionError(f"{where}: inertia tensor is not symmetric ({m[i][j]!r} != {m[j][i]!r})")
    ixx, iyy, izz = m[0][0], m[1][1], m[2][2]
    tolerance = 1e-9 * scale
    if min(ixx, iyy, izz) < -tolerance:
        raise ArmDescriptionError(f"{where}: inertia diagonal ({ixx!r}, {iyy!r}, {izz!r}) kg m2 has a negative "
                                  "entry: not physical (some public descriptions carry such errors; fix the URDF)")
    if ixx + iyy < izz - tolerance or iyy + izz < ixx - tolerance or ixx + izz < iyy - tolerance:
        raise ArmDescriptionError(f"{where}: inertia diagonal ({ixx!r}, {iyy!r}, {izz!r}) kg m2 breaks the "
                                  "triangle inequality (Ixx + Iyy >= Izz ...): not physical")
    minors = (ixx * iyy - m[0][1] ** 2, iyy * izz - m[1][2] ** 2, ixx * izz - m[0][2] ** 2)
    det = (ixx * (iyy * izz - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * izz - m[1][2] * m[2][0])
           + m[0][2] * (m[1][0] * m[2][1] - iyy * m[2][0]))
    if min(minors) < -tolerance * scale or det < -tolerance * scale * scale:
        raise ArmDescriptionError(f"{where}: inertia tensor {m!r} kg m2 is not positive semi-definite: not physical")
    if link.mass == 0.0 and scale > 1e-12:
        raise ArmDescriptionError(f"{where}: inertia without mass")


def check_description(arm: ArmDescription) -> None:
    """Structural checks; the URDF loader checks more (and names the URDF element)."""
    if arm.kind not in ("spatial", "planar"):
        raise ArmDescriptionError(f"arm {arm.name!r}: kind {arm.kind!r} is neither 'spatial' nor 'planar'")
    if not arm.name or not arm.name.replace("_", "").isalnum() or not arm.name.isascii():
        raise ArmDescriptionError(f"arm name {arm.name!r}: use letters, digits and '_' only (it names the FMU)")
    n = len(arm.joints)
    if n < 1:
        raise ArmDescriptionError(f"arm {arm.name!r}: no driven joint")
    if len(arm.links) != n or len(arm.drives) != n:
        raise ArmDescriptionError(f"arm {arm.name!r}: {n} joints but {len(arm.links)} links and "
                                  f"{len(arm.drives)} drives (one of each per driven joint)")
    if arm.kind == "planar" and len(arm.link_lengths) != n:
        raise ArmDescriptionError(f"planar arm {arm.name!r}: {n} joints but {len(arm.link_lengths)} link lengths")
    names = [j.name for j in arm.joints]
    if len(set(names)) != n:
        raise ArmDescriptionError(f"arm {arm.name!r}: joint names {names} repeat")
    for joint in arm.joints:
        _finite(joint.origin.xyz, f"joint {joint.name!r}: origin xyz")
        _finite(joint.origin.rpy, f"joint {joint.name!r}: origin rpy")
        _finite(joint.axis, f"joint {joint.name!r}: axis")
        norm = math.sqrt(sum(a * a for a in joint.axis))
        if abs(norm - 1.0) > 1e-6:
            raise ArmDescriptionError(f"joint {joint.name!r}: axis {joint.axis} is not a unit vector (norm {norm:g})")
        if joint.lower is not None and joint.upper is not None and not joint.lower <= joint.upper:
            raise ArmDescriptionError(f"joint {joint.name!r}: lower limit {joint.lower} above upper {joint.upper}")
    for link in arm.links:
        check_inertial(link)
    for i, drive in enumerate(arm.drives, start=1):
        for name in ("k_t", "r", "eta"):
            value = getattr(drive, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ArmDescriptionError(f"drive of joint {i}: {name} = {value!r} must be > 0")
        if not 0.0 < drive.eta <= 1.0:
            raise ArmDescriptionError(f"drive of joint {i}: eta = {drive.eta!r} must lie in (0, 1]")
        if not 0.0 <= drive.tau_c <= drive.tau_s:
            raise ArmDescriptionError(f"drive of joint {i}: need 0 <= tau_c <= tau_s, got tau_c = {drive.tau_c!r}, "
                                      f"tau_s = {drive.tau_s!r} N.m")
    if not 0.0 <= arm.jaw.tau_c <= arm.jaw.tau_s:
        raise ArmDescriptionError(f"jaw: need 0 <= tau_c <= tau_s, got {arm.jaw.tau_c!r}, {arm.jaw.tau_s!r} N.m")


# --- the paper's arm ------------------------------------------------------------------------------

PAPER_LINK_LENGTHS = (0.20, 0.18, 0.156)
"""l_1, l_2, l_3 [m] of the paper's numeric case (text after Eq. 28)."""

BRAVO_JOINT_DRIVES = (
    Drive(k_t=0.222, r=120.0, eta=0.8, tau_c=9.48, tau_s=11.376, b=0.5, J_r=0.288, I_max=6.0,
          R=1.0, L=43.2e-6, k_e=0.181),
    Drive(k_t=0.215, r=120.0, eta=0.8, tau_c=9.48, tau_s=11.376, b=0.5, J_r=0.288, I_max=6.0,
          R=2.3, L=64.8e-6, k_e=0.176),
    Drive(k_t=0.215, r=120.0, eta=0.8, tau_c=9.48, tau_s=11.376, b=0.5, J_r=0.288, I_max=6.0,
          R=2.3, L=64.8e-6, k_e=0.176),
)
"""Bravo 7 actuators 2-4 (datasheet k_t, r = 120, input friction 79 N.mm x 120 = 9.48 N.m);
eta 0.8, tau_s = 1.2 tau_c, b 0.5 N.m.s/rad and J_m 2e-5 kg m2 (J_r = r^2 J_m) are assumptions."""

BRAVO_JAW = Jaw(k_t=0.209, r=39.27, eta=0.7, G=12.0, tau_c=3.102, tau_s=3.722, I_max=6.0)
"""Bravo 7 actuator 7: datasheet k_t and ratio, input friction 79 N.mm x 39.27 = 3.10 N.m; eta 0.7,
G = 12 1/m (83 mm equivalent lever) and tau_s = 1.2 tau_c are assumptions."""


def planar3r(masses: Sequence[float] = (4.6, 3.6, 2.75),
             volumes: Sequence[float] = (2.36e-3, 1.85e-3, 1.41e-3)) -> ArmDescription:
    """The paper's planar 3R (Fig. 1, Eqs. 23-25) with Bravo-class drives and a Bravo-class jaw.

    Link masses and volumes split the Bravo 7 datasheet's 10.95 kg and 5.62 L (assumption); the
    estimator FMU's defaults keep them off (m_link = V_link = 0, the paper's case).
    """
    joints = tuple(Joint(f"joint{i + 1}", Origin((0.0 if i == 0 else PAPER_LINK_LENGTHS[i - 1], 0.0, 0.0)),
                         (0.0, 0.0, 1.0)) for i in range(3))
    links = tuple(Link(f"link{i + 1}", m, (0.5 * length, 0.0, 0.0), _rod_inertia(m, length), v,
                       (0.5 * length, 0.0, 0.0))
                  for i, (m, v, length) in enumerate(zip(masses, volumes, PAPER_LINK_LENGTHS)))
    return ArmDescription(
        name="planar3r", kind="planar", joints=joints, links=links,
        tool=Origin((PAPER_LINK_LENGTHS[-1], 0.0, 0.0)), drives=BRAVO_JOINT_DRIVES, jaw=BRAVO_JAW,
        link_lengths=PAPER_LINK_LENGTHS,
        sources={"geometry": "paper, text after Eq. (28)", "drives": "Reach Bravo 7 datasheet (actuators 2-4)",
                 "masses": "assumption: split of the Bravo 7 datasheet's 10.95 kg and 5.62 L"},
    )


def _rod_inertia(mass: float, length: float) -> Matrix:
    """Uniform slender rod along x about its centre [kg m2]."""
    i = mass * length * length / 12.0
    return ((0.0, 0.0, 0.0), (0.0, i, 0.0), (0.0, 0.0, i))
