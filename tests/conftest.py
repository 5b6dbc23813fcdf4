"""Shared helpers of the test suite: import paths, the two implementations side by side.

The compiled core (``armctl_core``) and the NumPy reference (``armctl.reference``) have
different Python APIs for the same contract (docs/DESIGN.md); the helpers here build the
same arm, controller and reference sample for both, so that tests can be parametrized over
the implementation.  The test modules of the core import ``armctl_core`` themselves, so a
missing core fails them loudly (it is never skipped); the reference-only tests still run.
Build the core with ``pip install --no-build-isolation .`` or put a build dir on PYTHONPATH.

Skip policy: no test skips on the core or on Pinocchio (the model oracle); both are required
test dependencies (the ``[test]`` extra). When ``CI=true`` the run stops before any test if a
required dependency (:data:`REQUIRED_MODULES`, :data:`REQUIRED_TOOLS`) is missing, so no test
that needs one can pass by being skipped.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import sys
from pathlib import Path

import numpy as np

try:
    import armctl.reference as ref
except ImportError:  # running from a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
    import armctl.reference as ref

try:
    import armctl_core as core
except ImportError:  # the core's own test modules import it and fail; see above
    core = None

#: Python modules the suite needs (the core, the Pinocchio oracle, the study and plot stacks).
REQUIRED_MODULES = ("armctl_core", "pinocchio", "pandas", "pyarrow", "distributed",
                    "matplotlib", "scipy", "mujoco")
#: Programs the C++ and embedding tests need.
REQUIRED_TOOLS = ("cmake", "ninja")


def missing_dependencies() -> list[str]:
    """Required modules and tools that are not available."""
    out = [m for m in REQUIRED_MODULES if importlib.util.find_spec(m) is None]
    return out + [t for t in REQUIRED_TOOLS if shutil.which(t) is None]


def pytest_sessionstart(session) -> None:
    """Under CI (``CI=true``) a missing required dependency fails the run up front."""
    if os.environ.get("CI", "").lower() in ("true", "1", "yes"):
        missing = missing_dependencies()
        if missing:
            import pytest

            pytest.exit(f"CI=true: required test dependencies missing: {', '.join(missing)} "
                        "(pip install '.[test]'; cmake and ninja on PATH)", returncode=3)


ARM_FIELDS = ("m1", "m2", "l1", "l2", "lc1", "lc2", "I1", "I2", "g")


def random_arm(rng: np.random.Generator) -> ref.ArmParams:
    """A physically valid arm with random parameters (lc inside the link, g > 0)."""
    l1, l2 = rng.uniform(0.1, 1.0, 2)
    return ref.ArmParams(
        m1=rng.uniform(0.1, 5.0),
        m2=rng.uniform(0.1, 5.0),
        l1=l1,
        l2=l2,
        lc1=rng.uniform(0.05, 1.0) * l1,
        lc2=rng.uniform(0.05, 1.0) * l2,
        I1=rng.uniform(1e-3, 0.2),
        I2=rng.uniform(1e-3, 0.2),
        g=rng.uniform(1.0, 10.0),
    )


def core_arm(arm: ref.ArmParams) -> core.ArmParams:
    """The core's ArmParams with the same values as a reference ArmParams."""
    return core.ArmParams(**{name: getattr(arm, name) for name in ARM_FIELDS})


def random_sample(rng: np.random.Generator):
    """A random reference sample (xd, xd_dot, xd_ddot) for both implementations."""
    xd, xd_dot, xd_ddot = rng.uniform(-1.5, 1.5, 2), rng.uniform(-2, 2, 2), rng.uniform(-3, 3, 2)
    return ref.ReferenceSample(xd, xd_dot, xd_ddot), core.ReferenceSample(xd, xd_dot, xd_ddot)


def random_network(rng: np.random.Generator, n_inputs: int, n_nodes: int):
    """Random centres (In, N) and widths (N,) for an RBF network."""
    return rng.uniform(-2.0, 2.0, (n_inputs, n_nodes)), rng.uniform(0.5, 3.0, n_nodes)


class Model:
    """The model functions of one implementation behind one interface (reference arms in)."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.lib = ref if name == "reference" else core

    def arm(self, arm: ref.ArmParams):
        return arm if self.name == "reference" else core_arm(arm)

    def inertia(self, arm, q):
        return np.asarray(self.lib.inertia(self.arm(arm), q))

    def coriolis(self, arm, q, qd):
        return np.asarray(self.lib.coriolis(self.arm(arm), q, qd))

    def gravity(self, arm, q):
        return np.asarray(self.lib.gravity(self.arm(arm), q))

    def potential_energy(self, arm, q) -> float:
        return float(self.lib.potential_energy(self.arm(arm), q))

    def kinetic_energy(self, arm, q, qd) -> float:
        return float(self.lib.kinetic_energy(self.arm(arm), q, qd))

    def forward_dynamics(self, arm, q, qd, tau, f):
        return np.asarray(self.lib.forward_dynamics(self.arm(arm), q, qd, tau, f))

    def __repr__(self) -> str:
        return self.name


IMPLEMENTATIONS = ("reference", "core")


def rel_diff(a, b) -> float:
    """max|a - b| / max|b| (normwise relative difference; 0 when both are all zero)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = float(np.max(np.abs(b))) if b.size else 0.0
    diff = float(np.max(np.abs(a - b))) if b.size else 0.0
    return diff / scale if scale > 0 else diff


def load_test_module(relpath: str, alias: str):
    """A helper module of the test tree by its path below tests/ (e.g.
    ``"parity/test_n_joint_parity.py"``), loaded under ``alias`` so that a test file can use
    another's models and calls without making tests/ a package."""
    path = Path(__file__).resolve().parent / relpath
    spec = importlib.util.spec_from_file_location(alias, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
