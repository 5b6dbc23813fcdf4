"""Models of the n-joint reference tests: the Franka Panda URDF of PyPI example-robot-data
(never downloaded at run time: it is a test dependency) and the paper's 2-link arm written as a
URDF by hand (joint axes z, gravity along -y so that angles from the horizontal match
sec. 2.1), independent of the reference's own code."""

from __future__ import annotations

import importlib.metadata

from armctl.reference.pin_model import PinModel

#: The Panda's gripper joints, locked (the 7 arm joints are controlled).
PANDA_FINGERS = ("panda_finger_joint1", "panda_finger_joint2")
#: The armature of the n-joint studies [kg m^2] (interface: 0.1 each joint).
ARMATURE = 0.1


def panda_urdf_path() -> str:
    """The path of panda.urdf inside the installed example-robot-data distribution."""
    files = importlib.metadata.files("example-robot-data") or []
    hits = [f for f in files if str(f).endswith("panda_description/urdf/panda.urdf")]
    if not hits:
        raise FileNotFoundError("example-robot-data has no panda_description/urdf/panda.urdf")
    return str(hits[0].locate())


def panda(armature: float = ARMATURE) -> PinModel:
    """The 7-joint Panda, fingers locked, ``armature`` on each joint."""
    return PinModel(panda_urdf_path(), locked_joints=PANDA_FINGERS, armature=armature)


def two_link_urdf(m1, m2, l1, lc1, lc2, I1, I2) -> str:
    """The planar 2-link arm of sec. 2.1 as a URDF: links along x at q = 0 (horizontal),
    revolute joints about z, centres of mass at lc_i on the link, I_i about the centre of mass
    (about z; the other axes do not enter a planar motion about z)."""
    def link(name, m, lc, izz):
        return (f'<link name="{name}"><inertial><origin xyz="{lc!r} 0 0"/>'
                f'<mass value="{m!r}"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" '
                f'izz="{izz!r}"/></inertial></link>')

    def joint(name, parent, child, x):
        return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/>'
                f'<child link="{child}"/><origin xyz="{x!r} 0 0"/><axis xyz="0 0 1"/>'
                '<limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/></joint>')

    return ('<?xml version="1.0"?><robot name="arm2"><link name="base"/>'
            + link("link1", m1, lc1, I1) + link("link2", m2, lc2, I2)
            + joint("joint1", "base", "link1", 0.0) + joint("joint2", "link1", "link2", l1)
            + "</robot>")


def random_state(rng, model, speed: float = 1.0):
    """A configuration inside the joint range and a velocity of size ``speed``."""
    lo, hi = model.q_min, model.q_max
    q = lo + (hi - lo) * (0.1 + 0.8 * rng.random(model.dof))
    return q, speed * rng.standard_normal(model.dof)



def scaled_urdf(path: str, fraction: float) -> str:
    """The URDF text of ``path`` with every link's mass and inertia tensor multiplied by
    ``fraction`` (centres of mass unchanged): the nominal model as a file both implementations
    read."""
    import xml.etree.ElementTree as ET

    root = ET.parse(path).getroot()
    for inertial in root.iter("inertial"):
        mass = inertial.find("mass")
        if mass is not None:
            mass.set("value", repr(fraction * float(mass.get("value"))))
        tensor = inertial.find("inertia")
        if tensor is not None:
            for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                if tensor.get(key) is not None:
                    tensor.set(key, repr(fraction * float(tensor.get(key))))
    return ET.tostring(root, encoding="unicode")
