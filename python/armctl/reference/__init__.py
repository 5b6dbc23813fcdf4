"""NumPy reference implementation of armctl: the specification in code.

This package implements, plainly and without optimisation, the contract written in
``docs/DESIGN.md``: the planar 2-link arm of Zhao, Song & Ai (2025), "Adaptive Robust
Control Schemes for an Uncertain 2-dof Manipulator Subjected to Disturbances", its
disturbance and reference, the RBF network, the backstepping controller (sec. 3.1,
eqs. 7 and 9), the filtered-variable (FV) controller (sec. 3.2, eq. 19), two baselines and
the closed-loop simulator.  The C++ core implements the same contract and is compared with
this package to 1e-12; the reference never imports the core, and keeps its own description
of every parameter (:mod:`armctl.reference.fields`).

One module per C++ header, named after it: :mod:`.model`, :mod:`.disturbance`,
:mod:`.trajectory`, :mod:`.rbf_network`, :mod:`.safety`, :mod:`.disturbance_observer`,
:mod:`.controller` (the step skeleton), :mod:`.backstepping_controller`,
:mod:`.fv_controller`, :mod:`.pd_controller`, :mod:`.computed_torque_controller`,
:mod:`.zero_controller`, :mod:`.simulator`, :mod:`.dynamics` (the model interface),
:mod:`.pin_model` (``pinocchio_model.hpp``) and :mod:`.gain_bound`.  Equation numbers are
the paper's; where the code departs from the print it says so ("erratum") and why.

Generic over the joint count n and the model (:mod:`.dynamics`, the model interface): the
paper's closed-form 2-link arm (:class:`ArmParams`, n = 2) or any URDF through Pinocchio
(:class:`PinModel`, :mod:`.pin_model`); the laws, the safety layer, the observer, the
disturbance (:meth:`DisturbanceParams.for_joints`), the sinusoid and the simulator take n from
the model.  For the 2-link arm every number is the closed form's, unchanged.

Conventions
-----------
* Joint angles ``q = [q1, q2]`` of the 2-link arm are measured from the horizontal (gravity
  along -y).
* Every joint vector is a NumPy array of shape (n,) unless stated; matrices are (n, n)
  (n = 2 for the paper's arm).
* The controllers are sampled: ``step`` computes the torque with the *current*
  estimates, then advances the adaptive laws by one forward-Euler step of length ``dt``.
* The simulator holds the torque over each control period and advances the plant
  ``x = (q, qd, omega)`` by ``substeps`` classical RK4 steps.
"""

from __future__ import annotations

from armctl.reference.backstepping_controller import BacksteppingController, BacksteppingParams
from armctl.reference.computed_torque_controller import (
    ComputedTorqueController,
    ComputedTorqueParams,
)
from armctl.reference.disturbance import DisturbanceParams, disturbance, exo_rate
from armctl.reference.disturbance_observer import DisturbanceObserverParams
from armctl.reference.dynamics import (
    DynamicsTerms,
    Model,
    coriolis,
    dof,
    dynamics_terms,
    forward_dynamics,
    gravity,
    inertia,
    is_model,
    min_inertia_eigenvalue,
)
from armctl.reference.fields import _real
from armctl.reference.fv_controller import FVController, FVParams, max_loop_gain
from armctl.reference.model import ArmParams, kinetic_energy, nominal, potential_energy
from armctl.reference.pd_controller import PDController, PDParams
from armctl.reference.pin_model import PinModel
from armctl.reference.rbf_network import RbfNetwork, default_centres
from armctl.reference.safety import SafetyParams
from armctl.reference.simulator import SimSettings, simulate
from armctl.reference.trajectory import ReferenceSample, SinusoidReference, sample_reference
from armctl.reference.zero_controller import ZeroController

__all__ = [
    "ArmParams", "inertia", "coriolis", "gravity", "potential_energy", "kinetic_energy",
    "forward_dynamics", "nominal", "DisturbanceParams", "disturbance", "exo_rate",
    "ReferenceSample", "SinusoidReference", "default_centres", "RbfNetwork", "SafetyParams",
    "DisturbanceObserverParams", "min_inertia_eigenvalue", "max_loop_gain",
    "BacksteppingParams", "BacksteppingController", "FVParams", "FVController",
    "ZeroController", "SimSettings", "simulate", "PDParams", "PDController",
    "ComputedTorqueParams", "ComputedTorqueController", "Model", "is_model", "dof",
    "DynamicsTerms", "dynamics_terms", "PinModel", "sample_reference",
]
_ = _real  # used by armctl.simulation (array checks naming the field)
