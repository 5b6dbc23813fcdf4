"""The step skeleton every controller of the reference shares (C++ ``controller.hpp``).

One control period, in this order (docs/DESIGN.md, docs/REALTIME.md):

1. dt and measurement checks (``SafetyParams``) before anything is touched;
2. the controller's law: the torque with the *current* estimates (:meth:`Controller._torque`);
3. + d_hat of the lumped-disturbance observer, when the params have one and it is enabled;
4. per-joint saturation; while any joint saturates the adaptive laws may be frozen
   (``freeze_on_saturation``: conditional integration, no wind-up);
5. the candidate estimates, one forward-Euler step of the adaptive laws
   (:meth:`Controller._adapt`);
6. commit, only when tau and every candidate are finite; otherwise the fault torque is
   returned and the state is exactly as it was.

A controller contributes its params, its law, its adaptive laws and its internals.  The
joint count n is that of the nominal model (``params.nominal.dof``); every joint vector has
shape (n,).
"""

from __future__ import annotations

import math

import numpy as np

from armctl import _limits
from armctl.reference.disturbance_observer import observer_initial, observer_update
from armctl.reference.dynamics import joint_vector, model_error
from armctl.reference.fields import _scalar
from armctl.reference.trajectory import ReferenceSample, _raw_sample


class Controller:
    """Base class: ``step``/``try_step`` around the law of a subclass.

    Subclasses set ``params`` (with ``safety`` and optionally ``observer`` and ``nominal``)
    and implement ``_torque``; adaptive ones also ``_reset_estimates`` and ``_adapt``.
    """

    n_adaptive_parameters = 0

    @property
    def n(self) -> int:
        """The joint count: that of the nominal model."""
        return int(self.params.nominal.dof)

    def reset(self) -> None:
        """Return the estimates to their initial values and forget the last step."""
        self._reset_estimates()
        self.observer_state = observer_initial(self.n)
        self.last_tau = np.zeros(self.n)
        self.saturated = False
        self._internals: dict = {}

    def _reset_estimates(self) -> None:
        """Set the estimates to their initial values (nothing to adapt by default)."""

    @property
    def internals(self) -> dict:
        """Values of the last step (see the subclass).  Empty before the first step."""
        return dict(self._internals)

    def step(self, t: float, q, qd, ref: ReferenceSample, dt: float) -> np.ndarray:
        """As :meth:`try_step`, but raises ValueError naming the field on a non-finite or
        out-of-range measurement or a bad dt (state unchanged) and returns only tau."""
        status, tau = self._step(t, q, qd, ref, dt, raise_on_fault=True)
        if status != "ok":
            raise ValueError(f"step at t={t}: {status} (state left unchanged)")
        return tau

    def try_step(self, t: float, q, qd, ref: ReferenceSample, dt: float):
        """One control step that never raises for bad values: ``(status, tau)`` with status
        "ok", "invalid_dt", "non_finite_input", "out_of_range_input" or "non_finite_output"
        (the names of ``armctl_core.Status``); on failure tau is the fault torque
        (``SafetyParams.fault_torque``) and the state is exactly as it was."""
        return self._step(t, q, qd, ref, dt, raise_on_fault=False)

    def _fault_torque(self) -> np.ndarray:
        """The torque a failed step returns (SafetyParams.fault_torque)."""
        return self.params.safety.fault(self.last_tau)

    def _step(self, t, q, qd, ref, dt, raise_on_fault):
        """One control period (the order of the module docstring); ``(status, tau)``.

        Args:
            t: sample time [s]; q, qd: measured joint angles [rad] and velocities [rad/s],
            shape (n,); ref: desired trajectory sample at t; dt: control period [s], > 0
            (the Euler step of the adaptive laws).
        """
        p = self.params
        t, dt = _scalar("t", t), _scalar("dt", dt)
        n = self.n
        q, qd, ref = joint_vector("q", q, n), joint_vector("qd", qd, n), _raw_sample(ref, n)
        fault = self._fault_torque()
        if not (math.isfinite(dt) and 0 < dt <= _limits.MAX_DT):
            if raise_on_fault:
                raise ValueError(f"dt: must be finite, > 0 and <= 3600 s (kMaxDt), got {dt!r}")
            return "invalid_dt", fault
        bad = p.safety.measurement_fault(t, q, qd, ref)  # before anything is updated
        if bad is not None:
            if raise_on_fault:
                raise ValueError(f"{bad[1]}: {bad[0]} (state left unchanged)")
            return bad[0], fault

        with np.errstate(all="ignore"):  # an overflow is caught by the finite check below
            tau, ctx = self._torque(t, q, qd, ref)
        observer = getattr(p, "observer", None)
        obs = self.observer_state
        if observer is not None and observer.enabled:
            obs = observer_update(observer, obs, p.nominal, q, qd, dt)
            tau = tau + obs["d_hat"]
        tau, saturated = p.safety.saturate(tau)
        frozen = saturated and p.safety.freeze_on_saturation  # frozen: no wind-up
        new = {} if frozen else self._adapt(ctx, dt)
        if not (np.all(np.isfinite(tau)) and np.all(np.isfinite(obs["d_hat"]))
                and all(np.all(np.isfinite(v)) for v in new.values())):
            if raise_on_fault:
                raise ValueError(f"step at t={t}: non_finite_output (state left unchanged)")
            return "non_finite_output", fault
        for name, value in new.items():
            setattr(self, name, value)
        if observer is not None and observer.enabled:
            obs["tau_prev"] = tau.copy()
            self.observer_state = obs
        self.last_tau = tau.copy()
        self.saturated = saturated
        self._internals = self._internals_of(ctx)
        return "ok", tau

    def _model_error(self, true_arm, q, qd, *, with_inertia: bool = True):
        """``(q, qd, d)``: q and qd checked as joint vectors (n,) and ``d`` the model error
        dM, dC, dG of the plant ``true_arm`` against ``params.nominal`` at (q, qd)
        (:func:`armctl.reference.dynamics.model_error`), for ``lumped_uncertainty``."""
        q = joint_vector("q", q, self.n)
        qd = joint_vector("qd", qd, self.n)
        return q, qd, model_error(true_arm, self.params.nominal, q, qd,
                                  with_inertia=with_inertia)

    def _torque(self, t, q, qd, ref: ReferenceSample):
        """The law's torque with the current estimates, and what ``_adapt`` and
        ``_internals_of`` need."""
        raise NotImplementedError

    def _adapt(self, ctx: dict, dt: float) -> dict:
        """The candidate estimates after one Euler step: ``{attribute: value}``."""
        return {}

    def _internals_of(self, ctx: dict) -> dict:
        """The internals of the step (after the commit)."""
        return dict(ctx)
