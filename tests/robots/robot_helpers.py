"""Shared pieces of the robot tests: Python ``pin`` models of the same URDFs (the independent
oracle of the compiled armctl_core.PinocchioModel), random states within the joint limits."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def pin_model(urdf: str, armature=0.0, gravity=(0.0, 0.0, -9.81)):
    """Python pin's model and data of a URDF string, armature on every joint, gravity (3,)."""
    model = pin.buildModelFromXML(urdf)
    model.armature[:] = armature
    model.gravity.linear = np.asarray(gravity, dtype=float)
    return model, model.createData()


def pin_terms(model, data, q, qd):
    """M (symmetrised crba), C (computeCoriolisMatrix), G and C qd + G (rnea at qdd = 0)."""
    m = pin.crba(model, data, q)
    m = np.triu(m) + np.triu(m, 1).T
    c = pin.computeCoriolisMatrix(model, data, q, qd).copy()
    g = pin.computeGeneralizedGravity(model, data, q).copy()
    b = pin.rnea(model, data, q, qd, np.zeros(model.nv)).copy()
    return m, c, g, b


def random_states(robot, rng: np.random.Generator, count: int, speed: float = 2.0):
    """count (q, qd) pairs: q uniform within the robot's position limits, |qd| <= speed."""
    for _ in range(count):
        yield (rng.uniform(robot.lower_position_limit, robot.upper_position_limit),
               rng.uniform(-speed, speed, robot.n))
