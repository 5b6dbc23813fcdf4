"""Closed-loop simulator of the reference (C++ ``simulator.hpp``): the plant (2) with the
exogenous system, held torque over each control period, classical RK4 substeps (the linear
exogenous system advanced exactly).

Generic over the plant (any model of :mod:`armctl.reference.dynamics`, n joints), the
controller (whose nominal model has the same n) and the trajectory (``sample(t)`` or any
callable ``t -> (xd, xd_dot, xd_ddot)``); the n-joint disturbance repeats the paper's 2-joint
pattern (:meth:`armctl.reference.disturbance.DisturbanceParams.for_joints`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from armctl import _limits
from armctl.reference import fields as fl
from armctl.reference.disturbance import DisturbanceParams, exo_transition
from armctl.reference.disturbance import disturbance as _disturbance_torque
from armctl.reference.dynamics import forward_dynamics
from armctl.reference.model import ArmParams
from armctl.reference.trajectory import ReferenceSample, SinusoidReference, sample_reference


@dataclass(eq=False)
class SimSettings(fl.Validated):
    """Settings of one closed-loop run (the core's rules and caps, checked as one object)."""

    dt: float = fl.real(1e-3, "s", "control period", "sec. 4.1", min=0.0,
                        min_inclusive=False, max=_limits.MAX_DT)
    substeps: int = fl.integer(0, "1", "RK4 steps per control period; 0: from the rate, the "
                               "fewest with dt/substeps <= 0.25 ms (not in the paper)",
                               min=0, max=_limits.MAX_SUBSTEPS)
    duration: float = fl.real(20.0, "s", "simulated time", "sec. 4.1", min="dt",
                              extra=("at most 1e9 control periods (duration/dt <= 1e9)",
                                     lambda v, s: v / s.dt <= _limits.MAX_PERIODS))
    q0: np.ndarray = fl.vector(lambda: np.array([0.3, 0.7]), "rad", "initial joint angles",
                               "sec. 4.1", shape=fl.joints(("q0", "qd0")))
    qd0: np.ndarray = fl.vector(lambda: np.array([0.0, 0.0]), "rad/s",
                                "initial joint velocities", "sec. 4.1",
                                shape=fl.joints(("q0", "qd0")))


def _rk4_period(
    arm,
    dist: DisturbanceParams,
    t0: float,
    x: np.ndarray,
    tau: np.ndarray,
    dt: float,
    substeps: int,
    exo: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """Advance x = [q, qd, omega] (3n,) from t0 to t0 + dt by ``substeps`` classical RK4 steps
    of the plant (2), tau held.

    The exogenous system ``omega_dot = Mexo omega`` is linear and independent of the arm, so
    omega is advanced exactly, ``omega(t + s) = e^{Mexo s} omega(t)``; the disturbance
    ``f(t) = F omega(t) + f_d(t)`` is then a known function of time, needed at the three
    distinct stage times t, t + h/2 (stages 2 and 3) and t + h, and RK4 integrates
    ``d/dt q = qd``, ``d/dt qd = M^{-1}(tau - f(t) - C qd - G)``.

    Args:
        exo: (e^{Mexo h/2}, e^{Mexo h}) for h = dt / substeps (computed here when None).
    """
    n = arm.dof
    h = dt / substeps
    e_half, e_full = exo if exo is not None else exo_propagator(dist, h)
    q, qd, omega = x[0:n], x[n:2 * n], x[2 * n:3 * n]
    for i in range(substeps):
        t = t0 + i * h
        omega_mid, omega_end = e_half @ omega, e_full @ omega
        f_start = _disturbance_torque(dist, t, omega)
        f_mid = _disturbance_torque(dist, t + 0.5 * h, omega_mid)
        f_end = _disturbance_torque(dist, t + h, omega_end)
        a1 = forward_dynamics(arm, q, qd, tau, f_start)
        v2 = qd + 0.5 * h * a1
        a2 = forward_dynamics(arm, q + 0.5 * h * qd, v2, tau, f_mid)
        v3 = qd + 0.5 * h * a2
        a3 = forward_dynamics(arm, q + 0.5 * h * v2, v3, tau, f_mid)
        v4 = qd + h * a3
        a4 = forward_dynamics(arm, q + h * v3, v4, tau, f_end)
        q = q + (h / 6.0) * (qd + 2.0 * v2 + 2.0 * v3 + v4)
        qd = qd + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        omega = omega_end
    return np.concatenate([q, qd, omega])


def exo_propagator(dist: DisturbanceParams, h: float) -> tuple[np.ndarray, np.ndarray]:
    """``(e^{Mexo h/2}, e^{Mexo h})``: the exogenous system over half and a whole RK4 step."""
    return exo_transition(dist, 0.5 * h), exo_transition(dist, h)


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
    substeps: int = 0,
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
        substeps: RK4 steps per control period, an integer >= 1, or 0 (the default): from the
            rate, the fewest with h = dt/substeps <= 0.25 ms (``_limits.substeps_for_rate``:
            4 at 1 kHz, 1 at 10 kHz; docs/INTEGRATOR.md).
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
    dt, duration = settings.dt, settings.duration
    substeps = _limits.resolve_substeps(dt, settings.substeps)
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
    exo = exo_propagator(dist, dt / substeps)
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
                x = _rk4_period(arm, dist, t, x, tau, dt, substeps, exo)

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
