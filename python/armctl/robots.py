"""Robots from packages: URDF models of real arms, the paper's arm as URDF, and MuJoCo models.

* :func:`load_robot` — ``load_robot("panda")`` (7 joints, fingers locked), ``"ur5"`` (6),
  ``"ur3"``, ``"ur10"``, ``"paper2"`` (the paper's 2-link arm, from :func:`arm_urdf`), ... as a
  :class:`Robot` record. The URDF files come from the PyPI package ``example-robot-data``
  (installed with the ``robots`` and ``test`` extras; nothing is downloaded at run time).
* :func:`arm_urdf` — the URDF of the paper's arm (``ArmParams``) whose M, C, G equal the
  closed form of ``cpp/include/armctl/model.hpp`` (sec. 2.1, eq. 1).
* :func:`mjcf_from_urdf` — an MJCF (MuJoCo) model compiled from the same URDF, with armature,
  damping and friction loss, inertias taken from the URDF (never from meshes), meshes stripped.

A robot's Pinocchio model, compiled (``armctl_core.PinocchioModel7`` ...):
``load_robot("panda").core_model()``; the NumPy/``pin`` one: ``armctl.reference.pin_model``.
docs/ROBOTS.md describes the checks (Pinocchio against the closed form, against MuJoCo, C++
against Python ``pin``).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

#: Armature (rotor inertia, kg m^2) given to every joint of a real robot by default: the URDFs
#: carry none, and without it the Panda's lambda_min(M) is 0.0045 kg m^2 over the sampled
#: joint range (the wrist), too small for the FV law's one-period gain bound at 1 kHz
#: (docs/ROBOTS.md).
DEFAULT_ARMATURE = 0.1

#: name -> (URDF path inside example-robot-data's robots folder, joints locked)
_PACKAGED = {
    "panda": ("panda_description/urdf/panda.urdf", ("panda_finger_joint1", "panda_finger_joint2")),
    "ur3": ("ur_description/urdf/ur3_robot.urdf", ()),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", ()),
    "ur10": ("ur_description/urdf/ur10_robot.urdf", ()),
    "z1": ("z1_description/urdf/z1.urdf", ()),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", ()),
}
#: Every robot load_robot knows.
ROBOTS = ("paper2", *_PACKAGED)

_MOVABLE = ("revolute", "prismatic", "continuous")


@dataclass(frozen=True)
class Robot:
    """A robot ready for the Pinocchio model and for MuJoCo (arrays of shape (n,)).

    ``urdf`` is the URDF XML with the locked joints made fixed (so Pinocchio and MuJoCo read
    the same n joints from it); ``urdf_path`` the packaged file it came from (None for
    generated ones); ``gravity`` (3,) m/s^2 in the world frame.
    """

    name: str
    urdf: str
    urdf_path: Path | None
    joint_names: tuple[str, ...]
    locked_joints: tuple[str, ...]
    lower_position_limit: np.ndarray
    upper_position_limit: np.ndarray
    velocity_limit: np.ndarray
    torque_limit: np.ndarray
    armature: np.ndarray
    gravity: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -9.81]))

    @property
    def n(self) -> int:
        """Joint count."""
        return len(self.joint_names)

    @property
    def q_mid(self) -> np.ndarray:
        """The middle of the position limits (n,): a configuration well inside the range."""
        return 0.5 * (self.lower_position_limit + self.upper_position_limit)

    def core_model(self, armature: Sequence[float] | float | None = None):
        """The compiled Pinocchio model (``armctl_core.PinocchioModel<n>``) of this robot, with
        ``armature`` (scalar or (n,); default: this record's)."""
        import armctl_core

        return armctl_core.PinocchioModel(self.urdf, armature=self._armature(armature),
                                          gravity=self.gravity)

    def mjcf(self, armature: Sequence[float] | float | None = None, **kw) -> str:
        """MJCF of this robot (:func:`mjcf_from_urdf`), with this record's armature and gravity
        unless given."""
        kw.setdefault("gravity", self.gravity)
        return mjcf_from_urdf(self.urdf, armature=self._armature(armature), **kw)

    def _armature(self, armature) -> np.ndarray:
        if armature is None:
            return self.armature.copy()
        return np.broadcast_to(np.asarray(armature, dtype=float), (self.n,)).copy()


# -------------------------------------------------------------------------------------------
# packaged robots
# -------------------------------------------------------------------------------------------


def robots_folder() -> Path:
    """The folder of example-robot-data's robot descriptions (a clear error if not installed)."""
    import importlib.metadata  # here: 20-30 ms of start-up that `armctl paper` never needs

    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise ModuleNotFoundError(
            "load_robot needs the PyPI package example-robot-data "
            "(pip install 'armctl[robots]')") from None
    folder = Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))
    if not folder.is_dir():
        raise FileNotFoundError(f"example-robot-data {dist.version}: no robots folder {folder}")
    return folder


def load_robot(name: str, armature: float | Sequence[float] = DEFAULT_ARMATURE) -> Robot:
    """The robot ``name`` (one of :data:`ROBOTS`) as a :class:`Robot`.

    ``armature``: scalar or (n,) kg m^2 given to every joint (default
    :data:`DEFAULT_ARMATURE`; ``"paper2"`` gets none by default — the paper's arm has none).
    """
    if name == "paper2":
        from armctl.reference import ArmParams

        arm = ArmParams()
        arm_default = 0.0 if armature is DEFAULT_ARMATURE else armature
        return robot_from_urdf("paper2", arm_urdf(arm), armature=arm_default,
                               gravity=(0.0, -arm.g, 0.0))
    if name not in _PACKAGED:
        raise ValueError(f"load_robot: unknown robot {name!r} (known: {', '.join(ROBOTS)})")
    rel, locked = _PACKAGED[name]
    path = robots_folder() / rel
    return robot_from_urdf(name, path, locked_joints=locked, armature=armature)


def robot_from_urdf(name: str, urdf: str | Path, locked_joints: Sequence[str] = (),
                    armature: float | Sequence[float] = DEFAULT_ARMATURE,
                    gravity: Sequence[float] = (0.0, 0.0, -9.81)) -> Robot:
    """A :class:`Robot` from a URDF file or XML string: ``locked_joints`` become fixed (at
    position 0); limits are read from the URDF's ``<limit>`` elements."""
    path = None
    if isinstance(urdf, Path) or not str(urdf).lstrip().startswith("<"):
        path = Path(urdf)
        if not path.is_file():
            raise ValueError(f"{path}: URDF file not found")
        text = path.read_text()
    else:
        text = str(urdf)
    where = str(path) if path else f"URDF string {name!r}"
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        raise ValueError(f"{where}: does not parse as XML ({e})") from None
    joints = {j.get("name"): j for j in root.iter("joint") if j.get("type") is not None}
    for lj in locked_joints:
        if lj not in joints or joints[lj].get("type") not in _MOVABLE:
            raise ValueError(f"{where}: locked joint {lj!r} is not a movable joint of the URDF")
        j = joints[lj]
        j.set("type", "fixed")
        for child in list(j):
            if child.tag in ("mimic", "limit", "axis", "dynamics", "safety_controller"):
                j.remove(child)
    movable = [j for j in joints.values() if j.get("type") in _MOVABLE]
    names, lo, hi, vel, eff = [], [], [], [], []
    for j in movable:
        lim = j.find("limit")

        def get(key: str, default: float, lim=lim) -> float:
            return float(lim.get(key, default)) if lim is not None else default

        names.append(j.get("name"))
        if j.get("type") == "continuous":
            lo.append(-math.pi)
            hi.append(math.pi)
        else:
            lo.append(get("lower", 0.0))
            hi.append(get("upper", 0.0))
        vel.append(get("velocity", math.inf))
        eff.append(get("effort", math.inf))
    n = len(names)
    arm = np.broadcast_to(np.asarray(armature, dtype=float), (n,)).copy()
    return Robot(name=name, urdf=ET.tostring(root, encoding="unicode"), urdf_path=path,
                 joint_names=tuple(names), locked_joints=tuple(locked_joints),
                 lower_position_limit=np.array(lo), upper_position_limit=np.array(hi),
                 velocity_limit=np.array(vel), torque_limit=np.array(eff), armature=arm,
                 gravity=np.asarray(gravity, dtype=float))


def with_payload(robot: Robot, mass: float) -> Robot:
    """``robot`` carrying a point mass of ``mass`` kg at the frame origin of its last link
    (the child link of its last movable joint in URDF order: the Panda's ``panda_link7``, the
    UR's ``wrist_3_link``). The mass is merged into that link's ``<inertial>``: the new centre
    of mass is the mass-weighted mean, the new inertia tensor the sum of both about it
    (parallel-axis theorem; the point mass has none of its own), written in the link frame
    (``rpy = 0``). This is what Pinocchio's ``Inertia`` addition does, so M(q) and G(q) grow by
    exactly the terms of a point mass there (tests/robots/test_robot_frontend.py checks it
    against Python pin). ``mass`` = 0 returns ``robot`` unchanged; TypeError/ValueError
    naming ``payload`` unless it is a finite real >= 0."""
    if isinstance(mass, (bool, np.bool_)) or not isinstance(mass, (int, float, np.integer,
                                                                   np.floating)):
        raise TypeError(f"payload: expected a mass in kg (a real number), got "
                        f"{type(mass).__name__} {mass!r}")
    mass = float(mass)
    if not (math.isfinite(mass) and mass >= 0):
        raise ValueError(f"payload: must be a finite mass >= 0 kg, got {mass!r}")
    if mass == 0:
        return robot
    root = ET.fromstring(robot.urdf)
    joints = {j.get("name"): j for j in root.iter("joint") if j.get("type") is not None}
    last = joints[robot.joint_names[-1]].find("child").get("link")
    link = next(x for x in root.iter("link") if x.get("name") == last)
    inertial = link.find("inertial")
    m0, c0, i0 = 0.0, np.zeros(3), np.zeros((3, 3))
    if inertial is not None:
        origin = inertial.find("origin")
        xyz = origin.get("xyz", "0 0 0") if origin is not None else "0 0 0"
        rpy = origin.get("rpy", "0 0 0") if origin is not None else "0 0 0"
        c0 = np.array([float(v) for v in xyz.split()])
        rot = _rpy_matrix(*(float(v) for v in rpy.split()))
        m0 = float(inertial.find("mass").get("value"))
        e = inertial.find("inertia")
        g = {k: float(e.get(k, 0.0)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        i0 = rot @ np.array([[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]],
                             [g["ixz"], g["iyz"], g["izz"]]]) @ rot.T
        link.remove(inertial)
    total = m0 + mass
    c = m0 * c0 / total  # the payload sits at the origin

    def shift(m: float, d: np.ndarray) -> np.ndarray:  # a point mass m at offset d
        return m * (float(d @ d) * np.eye(3) - np.outer(d, d))

    inertia = i0 + shift(m0, c0 - c) + shift(mass, -c)
    new = ET.SubElement(link, "inertial")
    ET.SubElement(new, "origin", xyz=" ".join(repr(float(v)) for v in c), rpy="0 0 0")
    ET.SubElement(new, "mass", value=repr(total))
    ET.SubElement(new, "inertia", **{k: repr(float(inertia[a, b])) for k, (a, b) in (
        ("ixx", (0, 0)), ("ixy", (0, 1)), ("ixz", (0, 2)), ("iyy", (1, 1)), ("iyz", (1, 2)),
        ("izz", (2, 2)))})
    return replace(robot, urdf=ET.tostring(root, encoding="unicode"))


def _rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw rotation Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y),
                              math.sin(y))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


# -------------------------------------------------------------------------------------------
# the paper's arm as URDF
# -------------------------------------------------------------------------------------------


def arm_urdf(arm, name: str = "paper2", torque_limit: float = 1000.0,
             velocity_limit: float = 100.0) -> str:
    """The URDF of the paper's 2-link arm (sec. 2.1) with the parameters of ``arm`` (an
    ``ArmParams`` of the reference or of the core: m1, m2, l1, l2, lc1, lc2, I1, I2).

    Joint axes z; link i lies along its x axis with its centre of mass at (lc_i, 0, 0) and the
    rotational inertia I_i about z at the centre of mass (eq. 1's M uses only that one; the
    other principal moments are set to I_i too, so the tensor is positive definite); joint 2
    sits at (l1, 0, 0) of link 1. Load it with gravity (0, -g, 0): then q = 0 is horizontal and
    M, C, G equal model.hpp's closed form (G1 with m1 lc1). The joint range is [-pi, pi];
    ``torque_limit`` (N m) and ``velocity_limit`` (rad/s) are placeholders (the paper has none).
    """
    def r(x: float) -> str:
        return repr(float(x))

    def link(i: int, m: float, lc: float, inertia: float) -> str:
        return (f'  <link name="link{i}">\n    <inertial>\n      <origin xyz="{r(lc)} 0 0"/>\n'
                f'      <mass value="{r(m)}"/>\n'
                f'      <inertia ixx="{r(inertia)}" ixy="0" ixz="0" iyy="{r(inertia)}" iyz="0"'
                f' izz="{r(inertia)}"/>\n    </inertial>\n  </link>\n')

    def joint(i: int, parent: str, x: float) -> str:
        return (f'  <joint name="joint{i}" type="revolute">\n    <parent link="{parent}"/>\n'
                f'    <child link="link{i}"/>\n    <origin xyz="{r(x)} 0 0"/>\n'
                f'    <axis xyz="0 0 1"/>\n'
                f'    <limit lower="{r(-math.pi)}" upper="{r(math.pi)}" effort="{r(torque_limit)}"'
                f' velocity="{r(velocity_limit)}"/>\n  </joint>\n')

    return (f'<?xml version="1.0"?>\n<robot name="{name}">\n  <link name="base"/>\n'
            + joint(1, "base", 0.0) + link(1, arm.m1, arm.lc1, arm.I1)
            + joint(2, "link1", arm.l1) + link(2, arm.m2, arm.lc2, arm.I2) + "</robot>\n")


# -------------------------------------------------------------------------------------------
# MuJoCo
# -------------------------------------------------------------------------------------------


def _urdf_for_mujoco(urdf: str | Path, strip_meshes: bool) -> str:
    """The URDF text with a ``<mujoco><compiler>`` element: inertias from the URDF, not from
    geometry; static bodies fused (as Pinocchio merges fixed joints); meshes stripped."""
    text = Path(urdf).read_text() if not str(urdf).lstrip().startswith("<") else str(urdf)
    root = ET.fromstring(text)
    if strip_meshes:
        for link in root.iter("link"):
            for child in list(link):
                if child.tag in ("visual", "collision"):
                    link.remove(child)
    for old in root.findall("mujoco"):
        root.remove(old)
    mj = ET.SubElement(root, "mujoco")
    ET.SubElement(mj, "compiler", inertiafromgeom="false", balanceinertia="false",
                  discardvisual="true" if strip_meshes else "false", fusestatic="true",
                  angle="radian")
    return ET.tostring(root, encoding="unicode")


def _per_joint(value, n: int, what: str) -> np.ndarray:
    v = np.asarray(value, dtype=float)
    if v.ndim > 1 or (v.ndim == 1 and v.shape[0] != n):
        raise ValueError(f"{what}: expected a scalar or {n} values, got shape {v.shape}")
    v = np.broadcast_to(v, (n,)).copy()
    if not np.all(np.isfinite(v)) or np.any(v < 0):
        raise ValueError(f"{what}: every value must be finite and >= 0, got {v}")
    return v


def mujoco_model_from_urdf(urdf: str | Path, armature: float | Sequence[float] = 0.0,
                           damping: float | Sequence[float] = 0.0,
                           frictionloss: float | Sequence[float] = 0.0,
                           strip_meshes: bool = True,
                           gravity: Sequence[float] = (0.0, 0.0, -9.81),
                           timestep: float = 1e-3, integrator: str = "RK4"):
    """A ``mujoco.MjModel`` compiled straight from the URDF (full double precision; the
    arguments as :func:`mjcf_from_urdf`). The URDF's own ``<dynamics>`` damping and friction
    are replaced by ``damping`` and ``frictionloss``."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(_urdf_for_mujoco(urdf, strip_meshes))
    model.dof_armature[:] = _per_joint(armature, model.nv, "armature")
    model.dof_damping[:] = _per_joint(damping, model.nv, "damping")
    model.dof_frictionloss[:] = _per_joint(frictionloss, model.nv, "frictionloss")
    model.opt.gravity[:] = np.asarray(gravity, dtype=float)
    model.opt.timestep = float(timestep)
    model.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}")
    return model


def mjcf_from_urdf(urdf: str | Path, armature: float | Sequence[float] = 0.0,
                   damping: float | Sequence[float] = 0.0,
                   frictionloss: float | Sequence[float] = 0.0, strip_meshes: bool = True,
                   gravity: Sequence[float] = (0.0, 0.0, -9.81), timestep: float = 1e-3,
                   integrator: str = "RK4") -> str:
    """MJCF text of the URDF (file path or XML string), compiled by MuJoCo's URDF importer.

    Inertias are the URDF's (``inertiafromgeom="false"``, no ``balanceinertia``); with
    ``strip_meshes`` every ``<visual>`` and ``<collision>`` is removed first (MuJoCo then needs
    no mesh file). ``armature`` (kg m^2), ``damping`` (N m s/rad) and ``frictionloss`` (N m):
    scalars or one value per joint in the URDF's joint order. ``gravity`` (3,) m/s^2,
    ``timestep`` (s) and ``integrator`` ("RK4", "Euler", "implicit", "implicitfast") go to
    ``<option>``. MuJoCo writes numbers with 6 significant digits: for comparisons finer than
    that use :func:`mujoco_model_from_urdf`, which keeps full precision.
    """
    import os
    import tempfile

    import mujoco

    model = mujoco_model_from_urdf(urdf, armature, damping, frictionloss, strip_meshes,
                                   gravity, timestep, integrator)
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "model.xml")
        mujoco.mj_saveLastXML(out, model)
        mjcf = ET.fromstring(Path(out).read_text())
    # saveLastXML writes the XML as parsed: the joint and option values set above go in here
    joints = list(mjcf.iter("joint"))
    for j, a, d, f in zip(joints, model.dof_armature, model.dof_damping, model.dof_frictionloss):
        j.set("armature", repr(float(a)))
        j.set("damping", repr(float(d)))
        j.set("frictionloss", repr(float(f)))
    for old in mjcf.findall("option"):
        mjcf.remove(old)
    option = ET.Element("option", gravity=" ".join(repr(float(g)) for g in gravity),
                        timestep=repr(float(timestep)), integrator=integrator)
    mjcf.insert(0, option)
    return ET.tostring(mjcf, encoding="unicode")
