"""Closed-loop simulator of the reference (C++ ``simulator.hpp``): the plant (2) with the
exogenous system, held torque over each control period, classical RK4 substeps.

Generic over the plant (any model of :mod:`armctl.reference.dynamics`, n joints), the
controller (whose nominal model has the same n) and the trajectory (``sample(t)`` or any
callable ``t -> (xd, xd_dot, xd_ddot)``); the n-joint disturbance repeats the paper's 2-joint
pattern (:meth:`armctl.reference.disturbance.DisturbanceParams.for_joints`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from armctl import _limits
from armctl.reference import fields as fl
from armctl.reference.disturbance import DisturbanceParams, exo_rate
from armctl.reference.disturbance import disturbance as _disturbance_torque
from armctl.reference.dynamics import forward_dynamics
from armctl.reference.model import ArmParams
from armctl.reference.trajectory import ReferenceSample, SinusoidReference, sample_reference


@dataclass(eq=False)
class SimSettings(fl.Validated):
    """Settings of one closed-loop run (the core's rules and caps, checked as one object)."""

    dt: float = fl.real(1e-3, "s", "control period", "sec. 4.1", min=0.0,
                        min_inclusive=False, max=_limits.MAX_DT)
    substeps: int = fl.integer(4, "1", "RK4 steps per control period (not in the paper)",
                               min=1, max=_limits.MAX_SUBSTEPS)
    duration: float = fl.real(20.0, "s", "simulated time", "sec. 4.1", min="dt",
                              extra=("at most 1e9 control periods (duration/dt <= 1e9)",
                                     lambda v, s: v / s.dt <= _limits.MAX_PERIODS))
    q0: np.ndarray = fl.vector(lambda: np.array([0.3, 0.7]), "rad", "initial joint angles",
                               "sec. 4.1", shape=fl.joints(("q0", "qd0")))
    qd0: np.ndarray = fl.vector(lambda: np.array([0.0, 0.0]), "rad/s",
                                "initial joint velocities", "sec. 4.1",
                                shape=fl.joints(("q0", "qd0")))


def _plant_rate(
    arm, dist: DisturbanceParams, t: float, x: np.ndarray, tau: np.ndarray
) -> np.ndarray:
    """Right-hand side of the plant (2) with the exogenous system, x = [q, qd, omega]
    (3n,), n = arm.dof.

    ``d/dt q = qd``, ``d/dt qd = M^{-1}(tau - f(t, omega) - C qd - G)``,
    ``d/dt omega = Mexo omega``.
    """
    n = arm.dof
    q, qd, omega = x[0:n], x[n:2 * n], x[2 * n:3 * n]
    f = _disturbance_torque(dist, t, omega)
    qdd = forward_dynamics(arm, q, qd, tau, f)
    return np.concatenate([qd, qdd, exo_rate(dist, omega)])


def _rk4_period(
    arm,
    dist: DisturbanceParams,
    t0: float,
    x: np.ndarray,
    tau: np.ndarray,
    dt: float,
    substeps: int,
) -> np.ndarray:
    """Advance x from t0 to t0 + dt by ``substeps`` classical RK4 steps, tau held."""
    h = dt / substeps
    for i in range(substeps):
        t = t0 + i * h
        k1 = _plant_rate(arm, dist, t, x, tau)
        k2 = _plant_rate(arm, dist, t + 0.5 * h, x + 0.5 * h * k1, tau)
        k3 = _plant_rate(arm, dist, t + 0.5 * h, x + 0.5 * h * k2, tau)
        k4 = _plant_rate(arm, dist, t + h, x + h * k3, tau)
        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x


def _controller_step(controller, t: float, q, qd, ref: ReferenceSample, dt: float):
    """``(status, tau)`` of one controller step, for the simulator's stopping rule.

    Controllers with ``try_step`` report their own status; for any other object (e.g. the
    zero controller) a non-finite torque counts as "non_finite_output".
    """
    try_step = getattr(controller, "try_step", None)
    if try_step is not None:
        status, tau = try_step(t, q, qd, ref, dt)
        return status, np.asarray(tau, dtype=float)
    with np.errstate(all="ignore"):
        tau = np.asarray(controller.step(t, q, qd, ref, dt), dtype=float)
    return ("ok" if np.all(np.isfinite(tau)) else "non_finite_output"), tau


#: The core's internal columns per controller class (Output::kInternals), for the budget.
_CORE_INTERNALS = {"BacksteppingController": 12, "FVController": 11, "PDController": 4,
                   "ComputedTorqueController": 6, "ZeroController": 0}


def simulate(
    controller,
    arm: ArmParams | None = None,
    disturbance: DisturbanceParams | None = None,
    reference=None,
    dt: float = 1e-3,
    substeps: int = 4,
    duration: float = 20.0,
    q0=None,
    qd0=None,
    *,
    memory_budget=None,
) -> dict:
    """Closed-loop simulation, DESIGN.md "Closed-loop simulator".

    For k = 0..n (n = round(duration / dt), t_k = k dt): record the plant state at t_k;
    sample the reference; tau_k = controller.step(t_k, q, qd, ref, dt); record tau_k, the
    disturbance f(t_k, omega_k), the true lumped uncertainty at t_k and the internals; if
    k < n, advance (q, qd, omega) to t_{k+1} by ``substeps`` RK4 steps with tau_k held.

    The controller is used as given (it is not reset): pass a fresh one, or call its
    ``reset()``, for a run from the initial estimates.

    Args:
        controller: a BacksteppingController, FVController, ZeroController or any object
            with ``step``, ``internals`` and ``lumped_uncertainty`` of the same form, for
            the plant's joint count n (its ``n``, when it has one, must equal ``arm.dof``).
        arm: the true plant, any model of :mod:`armctl.reference.dynamics` with n joints
            (default ArmParams(), n = 2).
        disturbance: the disturbance, for n joints (default
            DisturbanceParams.for_joints(n): the paper's for n = 2); omega(0) = omega0.
        reference: any object with ``sample(t) -> ReferenceSample`` or any callable
            ``t -> (xd, xd_dot, xd_ddot)``, each of shape (n,) (default
            SinusoidReference(), the paper's [sin t, cos t]; n = 2 only).
        dt: control period [s], > 0.
        substeps: RK4 steps per control period, integer >= 1.
        duration: simulated time [s], >= dt, at most 1e9 periods (the core's rules).
        q0, qd0: initial joint angles [rad] and velocities [rad/s], shape (n,) (sec. 4.1;
            defaults: the paper's [0.3, 0.7] repeated over the joints, qd0 = 0).
        memory_budget: bytes (or a size such as "2GiB") the outputs may take, as the core
            counts them (float64 arrays); default ARMCTL_MEMORY_BUDGET, else 2 GiB. A run
            above it raises MemoryError before anything runs (armctl._limits).

    Returns:
        dict of numpy arrays with one row per recorded sample: ``t`` (n+1,), ``q``,
        ``qd``, ``omega``, ``xd``, ``xd_dot``, ``xd_ddot``, ``tau``, ``f``, ``mu`` (each
        (n+1, joints)), one key per controller internal, plus
        ``status`` and ``failed_step`` (int; -1 when ok).  Stopping rule (DESIGN.md): if
        the plant state at t_k is non-finite, the run stops with status "diverged" and
        failed_step = k; if the controller's step at t_k fails (``try_step`` returns a
        status other than "ok", or a controller without ``try_step`` returns a non-finite
        torque: "non_finite_output"), the run stops with that status and failed_step = k.
        Either way rows 0..k-1 (the last good samples) are kept.
    """
    arm = ArmParams() if arm is None else arm
    joints = int(arm.dof)
    dist = DisturbanceParams.for_joints(joints) if disturbance is None else disturbance
    reference = SinusoidReference.for_joints(joints) if reference is None else reference
    if q0 is None:  # sec. 4.1: [0.3, 0.7], repeated over the joints (i mod 2)
        q0 = np.array([0.3, 0.7])[np.arange(joints) % 2]
    qd0 = np.zeros(joints) if qd0 is None else qd0
    if dist.n != joints:
        raise ValueError(f"disturbance: has {dist.n} joints, the plant {joints} "
                         "(DisturbanceParams.for_joints)")
    # The core's rules and caps (simulator.hpp, armctl._limits), checked before anything runs.
    settings = SimSettings(dt=dt, substeps=substeps, duration=duration, q0=q0, qd0=qd0)
    dt, substeps, duration = settings.dt, settings.substeps, settings.duration
    q0, qd0 = settings.q0, settings.qd0
    if q0.shape != (joints,):
        raise ValueError(f"SimSettings.q0: must have shape ({joints},) for the {joints}-joint "
                         f"plant (got {q0.shape})")
    ctrl_joints = getattr(controller, "n", joints)
    if ctrl_joints != joints:
        raise ValueError(f"controller: has {ctrl_joints} joints, the plant {joints}")
    _limits.check_memory(dt, duration, _CORE_INTERNALS.get(type(controller).__name__, 0),
                         memory_budget)

    n = round(duration / dt)
    x = np.concatenate([q0, qd0, dist.omega0])
    rows: dict[str, list] = {
        k: [] for k in ("t", "q", "qd", "omega", "xd", "xd_dot", "xd_ddot", "tau", "f", "mu")
    }
    internal_rows: dict[str, list] = {}
    status, failed_step = "ok", -1

    for k in range(n + 1):
        t = k * dt
        if not np.all(np.isfinite(x)):  # the state at t_k: rows 0..k-1 are kept
            status, failed_step = "diverged", k
            break
        q, qd = x[0:joints].copy(), x[joints:2 * joints].copy()
        omega = x[2 * joints:3 * joints].copy()
        ref = sample_reference(reference, t)
        step_status, tau = _controller_step(controller, t, q, qd, ref, dt)
        if step_status != "ok":  # the step failed at t_k: rows 0..k-1 are kept
            status, failed_step = step_status, k
            break

        rows["t"].append(t)
        rows["q"].append(q)
        rows["qd"].append(qd)
        rows["omega"].append(omega)
        rows["xd"].append(np.asarray(ref.xd, dtype=float))
        rows["xd_dot"].append(np.asarray(ref.xd_dot, dtype=float))
        rows["xd_ddot"].append(np.asarray(ref.xd_ddot, dtype=float))
        rows["tau"].append(tau)
        rows["f"].append(_disturbance_torque(dist, t, omega))
        rows["mu"].append(controller.lumped_uncertainty(arm, t, q, qd, ref))
        for name, value in controller.internals.items():
            if name in rows:
                raise ValueError(f"controller internal {name!r} clashes with a simulator key")
            internal_rows.setdefault(name, []).append(np.array(value, dtype=float))

        if k < n:
            with np.errstate(all="ignore"):  # a diverging run may overflow; checked at k + 1
                x = _rk4_period(arm, dist, t, x, tau, dt, substeps)

    # (n_rows,) for t, (n_rows, joints) for the rest, also when no row was kept
    width = {"t": ()}
    result: dict = {
        name: np.array(values, dtype=float).reshape((len(values),) + width.get(name, (joints,)))
        for name, values in rows.items()
    }
    result.update({name: np.array(values) for name, values in internal_rows.items()})
    result["status"] = status
    result["failed_step"] = failed_step
    return result


# ----------------------------------------------------------------------------------------
# Baselines (not in the paper; docs/STUDIES.md): PD + gravity compensation, computed torque
# ----------------------------------------------------------------------------------------
