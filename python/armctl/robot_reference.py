"""``armctl.simulate(controller, robot=..., implementation="reference")``: a robot run on the
NumPy reference (:mod:`armctl.reference`), the independent counterpart of the core's n-joint
loop (:func:`armctl.robot_sim.simulate_robot`).

The configuration is the one :func:`armctl.robot_sim.robot_objects` checks and records (same
defaults, same errors); only the computation changes:

* plant: :class:`armctl.reference.PinModel` (Python Pinocchio, PyPI ``pin``) of the robot's URDF
  with the payload and the armature, as the core's PinocchioModel<n> reads them;
* nominal: the nominal robot's PinModel scaled by ``known_fraction`` (masses, inertia tensors
  and armature, sec. 4's "60 % known"), as ``PinocchioModel.scaled``;
* controller: the reference's law (``FVParams.for_model(nominal, n_nodes)`` ...) with the same
  gain overrides (``gains=``, ``initial=``, ``hardened``);
* disturbance: the same DisturbanceParams<n> values (sec. 4's pattern, scaled per joint);
* trajectory: the reference's own sinusoid, quintic (:mod:`armctl.reference.quintic`) and
  spline (:mod:`armctl.reference.spline`) built from the same data; a callable runs as given;
* loop: :func:`armctl.reference.simulate` (RK4 with ``substeps``, the exosystem exact).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping

import numpy as np

from armctl import overrides
from armctl.registry import REGISTRY


def reference_models(o: dict):
    """``(plant, nominal)`` PinModels of :func:`armctl.robot_sim.robot_objects`' output ``o``:
    the loaded robot (payload in its URDF) with its armature, and the nominal robot scaled by
    ``known_fraction``."""
    from armctl import reference as R

    loaded, nom = o["loaded"], o["nominal_robot"]
    plant = R.PinModel(loaded.urdf, armature=loaded.armature, gravity=loaded.gravity,
                       name=loaded.name)
    nominal = R.PinModel(nom.urdf, armature=nom.armature, gravity=nom.gravity, name=nom.name)
    return plant, nominal.scaled(o["config"]["known_fraction"])


def reference_controller(controller: str, o: dict, nominal):
    """The reference controller of ``controller`` with the gains, initial estimates and
    preset of ``o["config"]`` on the reference ``nominal`` model."""
    spec = REGISTRY[controller]
    cfg = o["config"]
    params_cls = spec.reference_params_class()
    if spec.has_network:
        base = params_cls.for_model(nominal, n_nodes=cfg["n_nodes"])
    else:
        base = params_cls.for_model(nominal)
    params = overrides.build_reference(params_cls, {**o["gains"], **o["initial"]}, base)
    if cfg["hardened"]:
        fields = {f.name: getattr(params, f.name) for f in dataclasses.fields(params)}
        params = params_cls.hardened(cfg["dt"], **fields)
    return spec.reference_controller_class()(params)


def reference_disturbance(core_dist):
    """The reference DisturbanceParams with the values of the core's DisturbanceParams<n>
    (field by field over the reference's own field list, which converts and checks them)."""
    from armctl import reference as R

    return R.DisturbanceParams(**{f.name: getattr(core_dist, f.name)
                                  for f in dataclasses.fields(R.DisturbanceParams)})


def reference_trajectory(trajectory, o: dict):
    """The reference's own trajectory for the run of ``o``: the sinusoid of the recorded
    amplitude, frequency, phase and offset; a quintic or spline rebuilt from its data by
    :mod:`armctl.reference.quintic` / :mod:`armctl.reference.spline`; anything else (a
    callable, an object with ``sample``) the checked sampler itself."""
    from armctl import reference as R
    from armctl.reference.quintic import QuinticTrajectory
    from armctl.reference.spline import SplineTrajectory

    ref = o["reference"]
    desc = o["config"]["trajectory"]
    if trajectory is None or isinstance(trajectory, Mapping):
        kind = desc["kind"]
    else:
        kind = None
    source = ref if ref is not None else getattr(trajectory, "_impl", trajectory)
    name = type(source).__name__
    if kind == "sinusoid" or name.startswith("SinusoidReference"):
        return R.SinusoidReference(**{k: np.array(getattr(source, k), dtype=float)
                                      for k in ("amplitude", "frequency", "phase", "offset")})
    if name.startswith("QuinticTrajectory"):
        return QuinticTrajectory(np.array(source.q0), np.array(source.q1), float(source.t0),
                                 float(source.t1))
    if name.startswith("SplineTrajectory"):
        return SplineTrajectory(np.array(source.times), np.array(source.positions),
                                str(source.boundary))
    return o["sampler"]


def simulate_reference(controller: str, o: dict, trajectory, memory_budget=None):
    """The run of :func:`armctl.robot_sim.robot_objects`' output ``o`` on the reference; the
    same :class:`armctl.simulation.SimulationResult` as the core's (``implementation =
    "reference"``)."""
    from armctl import reference as R
    from armctl.simulation import SIGNALS, SimulationResult, _jsonable

    plant, nominal = reference_models(o)
    ctrl = reference_controller(controller, o, nominal)
    cfg = o["config"]
    t0 = time.perf_counter()
    raw = R.simulate(ctrl, plant, reference_disturbance(o["disturbance"]),
                     reference_trajectory(trajectory, o), dt=cfg["dt"],
                     substeps=cfg["substeps"], duration=cfg["duration"], q0=o["q0"],
                     qd0=o["qd0"], memory_budget=memory_budget)
    wall = time.perf_counter() - t0
    internals = {k: np.asarray(v) for k, v in raw.items()
                 if k not in SIGNALS and k not in ("status", "failed_step")}
    arrays = {name: np.asarray(raw[name]) for name in SIGNALS}
    return SimulationResult(
        controller=controller, implementation="reference", config=_jsonable(cfg),
        internals=internals, status=str(raw["status"]), failed_step=int(raw["failed_step"]),
        wall_time=wall, n_adaptive_parameters=int(ctrl.n_adaptive_parameters), **arrays)
