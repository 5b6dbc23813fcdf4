"""Metrics of one closed-loop run: pure functions of a :class:`armctl.SimulationResult`.

They turn the paper's qualitative claims (sec. 4; Theorems 1-2, Remarks 1-2) into numbers:

* tracking precision — max |e| and RMS e per joint over the steady part ``t ≥ t_from``
  (e = q − x_d: z1 of sec. 3.1, e of sec. 3.2);
* effort — max |τ| per joint, over the whole run and over ``t ≥ t_from``;
* chattering — total variation of τ per second, ``Σ_k |τ_{k+1} − τ_k| / T`` per joint over
  ``t ≥ t_from`` (a smooth τ has a TV rate of the order of its amplitude times its frequency;
  a switching τ has one of the order of its amplitude times the control rate);
* boundedness (Theorem 1, Theorem 2 objective Q1) — the run completed and every recorded
  signal is finite and below :data:`BOUND` in magnitude;
* tracking (:func:`tracks`) — late max |e| within :data:`TRACK_E_TOL` and max |τ| within
  :data:`TRACK_TAU_LIMIT`: what a reader means by "the controller works";
* convergence (Theorem 2) — max |e| over successive windows;
* the bound of Fig. 12 — the fraction of samples with ‖μ̄‖ ≤ â φ.

Nothing here runs a simulation; :func:`summarize` gathers everything into a JSON-able dict.
"""

from __future__ import annotations

import math

import numpy as np

from armctl.registry import REGISTRY

#: Steady-state window start (s): the tracking bounds and reported metrics use t ≥ 10 s.
T_FROM = 10.0
#: Magnitude below which a signal counts as bounded (rad, rad/s, N·m, estimates): a loop whose
#: torque or estimates pass 1e6 has, for a 2 kg arm, left any physical meaning behind.
BOUND = 1e6
#: Windows (s) for the convergence check of Theorem 2.
WINDOW = 5.0


def _mask(t: np.ndarray, t_from: float | None) -> np.ndarray:
    if t_from is None:
        return np.ones_like(t, dtype=bool)
    return t >= t_from - 1e-9


def _per_joint(x: np.ndarray) -> list[float]:
    return [float(v) for v in np.atleast_1d(x)]


def max_abs_error(result, t_from: float | None = T_FROM) -> list[float]:
    """max |q_i − x_d,i| over t ≥ t_from, per joint (rad)."""
    m = _mask(result.t, t_from)
    return _per_joint(np.max(np.abs(result.error[m]), axis=0)) if m.any() else [math.nan] * 2


def rms_error(result, t_from: float | None = T_FROM) -> list[float]:
    """Root mean square of q_i − x_d,i over t ≥ t_from, per joint (rad)."""
    m = _mask(result.t, t_from)
    if not m.any():
        return [math.nan] * 2
    return _per_joint(np.sqrt(np.mean(result.error[m] ** 2, axis=0)))


def max_abs_torque(result, t_from: float | None = None) -> list[float]:
    """max |τ_i| per joint (N·m), over the whole run (``t_from=None``) or over t ≥ t_from."""
    m = _mask(result.t, t_from)
    return _per_joint(np.max(np.abs(result.tau[m]), axis=0)) if m.any() else [math.nan] * 2


def torque_variation_rate(result, t_from: float | None = T_FROM) -> list[float]:
    """Total variation of τ_i per second over t ≥ t_from, per joint (N·m/s): chattering."""
    m = _mask(result.t, t_from)
    t, tau = result.t[m], result.tau[m]
    if len(t) < 2 or t[-1] <= t[0]:
        return [math.nan] * 2
    return _per_joint(np.sum(np.abs(np.diff(tau, axis=0)), axis=0) / (t[-1] - t[0]))


def final_estimates(result) -> dict[str, float]:
    """The adaptive estimates at the last sample: θ̂ and ‖Ŵ‖_F (backstepping), â and θ̂ (FV)."""
    spec = REGISTRY.get(result.controller)
    out = {}
    for name in spec.estimates if spec is not None else ():
        if name in result.internals and len(result.internals[name]):
            out[name] = float(np.asarray(result.internals[name])[-1])
    return out


def _signal_extremes(result) -> list[tuple[float, float]]:
    """(min, max) of every non-empty recorded signal: two passes over each array and no
    temporary |x| (NaN propagates through both, so a NaN or an infinity shows in them)."""
    out = []
    for value in result.signals().values():
        a = np.asarray(value, dtype=float)
        if a.size:
            out.append((a.min(), a.max()))
    return out


def _peak(lo, hi) -> float:
    """max |x| from min and max: exact (negation is), NaN when either is NaN."""
    return float(np.maximum(-lo, hi))


def max_abs_signal(result, _extremes=None) -> float:
    """The largest magnitude of any recorded signal (plant, reference, τ, μ and internals)."""
    peak = 0.0
    for lo, hi in _signal_extremes(result) if _extremes is None else _extremes:
        peak = max(peak, _peak(lo, hi))
    return peak


def is_bounded(result, bound: float = BOUND, _extremes=None) -> bool:
    """True when the run completed and every recorded signal is finite and below ``bound``."""
    if not result.ok:
        return False
    return all(np.isfinite(lo) and np.isfinite(hi) and _peak(lo, hi) < bound
               for lo, hi in (_signal_extremes(result) if _extremes is None else _extremes))


def window_max_error(result, window: float = WINDOW) -> list[dict]:
    """max |e_i| over successive windows [0, w), [w, 2w), ... ; one dict per window."""
    t = result.t
    out = []
    if not len(t):
        return out
    abs_e = np.abs(result.error)
    start = 0.0
    while start < t[-1] - 1e-9:
        stop = start + window
        # the samples with start <= t < stop (up to 1e-9 s), t in time order: a slice
        lo = int(np.searchsorted(t, start - 1e-9, side="left"))
        hi = len(t) if stop >= t[-1] - 1e-9 else int(np.searchsorted(t, stop - 1e-9,
                                                                       side="left"))
        if hi > lo:
            out.append({"from": start, "to": min(stop, float(t[-1])),
                        "max_abs_e": _per_joint(np.max(abs_e[lo:hi], axis=0))})
        start = stop
    return out


def error_decreasing(windows: list[dict], skip: int = 1) -> bool:
    """True when max |e| (worse joint) strictly decreases from each window to the next,
    ignoring the first ``skip`` windows (the transient from q(0) ≠ x_d(0))."""
    peaks = [max(w["max_abs_e"]) for w in windows[skip:]]
    return len(peaks) >= 2 and all(b < a for a, b in zip(peaks, peaks[1:]))


def estimate_changes(result, window: float = WINDOW) -> dict[str, list[float]]:
    """Change of each adaptive estimate over successive windows [0, w), [w, 2w), ...

    The FV laws (19) are pure integrators of non-negative rates (θ̂̇ = 2‖s‖, â̇ = ‖s‖φ), so
    â and θ̂ never decrease and stay bounded only if ∫‖s‖ dt converges: a run supports that
    only while their growth per window is falling.
    """
    t = result.t
    out: dict[str, list[float]] = {}
    if not len(t):
        return out
    edges = list(np.arange(0.0, float(t[-1]) + 1e-9, window))
    if edges[-1] < t[-1] - 1e-9:
        edges.append(float(t[-1]))
    for name in final_estimates(result):
        x = np.asarray(result.internals[name], dtype=float)
        values = np.interp(edges, t, x)
        out[name] = [float(b - a) for a, b in zip(values, values[1:])]
    return out


def growth_falling(changes: dict[str, list[float]]) -> bool:
    """True when no estimate is still growing at a steady or rising pace: each one either did
    not grow over the last window (a change ≤ 0, as with leakage or a projection that pulls it
    back) or grew less than over the window before."""
    return bool(changes) and all(len(d) >= 2 and (d[-1] <= 0 or d[-1] < d[-2])
                                 for d in changes.values())


def nn_approximation(result, t_from: float | None = T_FROM) -> dict[str, list[float]]:
    """Backstepping (Fig. 6): RMS of μ and of μ − ŴᵀS per joint over t ≥ t_from (N·m)."""
    if "nn_output" not in result.internals:
        return {}
    m = _mask(result.t, t_from)
    mu, est = result.mu[m], np.asarray(result.internals["nn_output"])[m]
    return {"mu_rms": _per_joint(np.sqrt(np.mean(mu ** 2, axis=0))),
            "error_rms": _per_joint(np.sqrt(np.mean((mu - est) ** 2, axis=0)))}


def bound_fraction(result, t_from: float | None = T_FROM) -> float:
    """FV (Fig. 12): the fraction of samples over t ≥ t_from with ‖μ̄‖ ≤ â φ."""
    if "a_phi" not in result.internals:
        return math.nan
    m = _mask(result.t, t_from)
    if not m.any():
        return math.nan
    mu_norm = np.linalg.norm(result.mu[m], axis=1)
    return float(np.mean(mu_norm <= np.asarray(result.internals["a_phi"])[m]))


class _ErrorOnce:
    """``result`` with its tracking error (a property computing q − x_d on every read)
    computed once, for the several metrics of :func:`summarize` that read it."""

    def __init__(self, result):
        self._result = result
        self.error = result.error

    def __getattr__(self, name):
        return getattr(self._result, name)


def summarize(result, t_from: float = T_FROM, bound: float = BOUND) -> dict:
    """Every metric of one run, as a JSON-able dict."""
    result = _ErrorOnce(result)
    extremes = _signal_extremes(result)
    windows = window_max_error(result)
    out = {
        "controller": result.controller,
        "implementation": result.implementation,
        "dt": float(result.config.get("dt", math.nan)),
        "rate_hz": 1.0 / float(result.config.get("dt", math.nan)),
        "duration": float(result.config.get("duration", math.nan)),
        "n_nodes": int(result.config.get("n_nodes", 0)),
        "status": result.status,
        "failed_step": int(result.failed_step),
        "wall_time_s": float(result.wall_time),
        "t_from": float(t_from),
        "max_abs_e": max_abs_error(result, t_from),
        "rms_e": rms_error(result, t_from),
        "max_abs_tau": max_abs_torque(result, None),
        "max_abs_tau_steady": max_abs_torque(result, t_from),
        "tau_variation_per_s": torque_variation_rate(result, t_from),
        "final_estimates": final_estimates(result),
        "n_adaptive_parameters": int(result.n_adaptive_parameters),
        "bound": float(bound),
        "max_abs_signal": max_abs_signal(result, extremes),
        "bounded": is_bounded(result, bound, extremes),
        "tracks": tracks(result, t_from),
        "windows": windows,
        "error_decreasing": error_decreasing(windows),
        "estimate_changes": estimate_changes(result),
    }
    extra = REGISTRY[result.controller].extra_metrics if result.controller in REGISTRY else ()
    if "nn_approximation" in extra:
        out["nn_approximation"] = nn_approximation(result, t_from)
    if "mu_bar_le_a_phi_fraction" in extra:
        out["mu_bar_le_a_phi_fraction"] = bound_fraction(result, t_from)
    return out


# --------------------------------------------------------------------------------------------
# Trends over a long horizon (armctl.longrun): is the error growing, settling or decaying?

#: Fitted change of max |e| over the last half of the horizon above which the error is
#: "growing" (+25 %), and below which it is "decaying" (−20 %, the same factor inverted).
TREND_GROWING = 1.25
TREND_DECAYING = 1.0 / TREND_GROWING
#: Windows in the last half the trend fit needs at least.
TREND_MIN_WINDOWS = 3


def log_linear_rate(times, values) -> float:
    """Least-squares slope r (1/s) of log(values) against times: values ≈ c·exp(r t)."""
    t = np.asarray(times, dtype=float)
    y = np.log(np.maximum(np.asarray(values, dtype=float), 1e-300))
    if len(t) < 2 or np.ptp(t) == 0:
        return math.nan
    tc = t - t.mean()
    return float(np.dot(tc, y - y.mean()) / np.dot(tc, tc))


def _last_half(windows: list[dict], horizon: float) -> list[dict]:
    return [w for w in windows if w["from"] >= horizon / 2 - 1e-9]


def _diverged_at(windows: list[dict], status: str, failed_time, bound: float):
    if status != "ok":
        return failed_time if failed_time is not None else (
            windows[-1]["to"] if windows else 0.0)
    for w in windows:
        if not (w["max_abs_signal"] < bound):
            return w["from"]
    return None


def error_trend(windows: list[dict], horizon: float, status: str = "ok", failed_time=None,
                bound: float = BOUND) -> dict:
    """Trend verdict of the tracking error over the last half of the horizon.

    ``windows``: per-window summaries with ``from``, ``to`` (s), ``max_abs_e`` (per joint) and
    ``max_abs_signal`` (see :class:`armctl.longrun.WindowAccumulator`). The run is
    **diverged** (with the time) when it stopped (``status`` not ok, at ``failed_time``) or a
    window's largest signal reached ``bound``. Otherwise, for each joint, a least-squares fit
    of log(max |e|) against the windows' mid times over the windows starting at or after
    horizon/2 gives a rate r, and the fitted change over the last half is
    g = exp(r · horizon/2): **growing** when some joint has g > :data:`TREND_GROWING`,
    **decaying** when every joint has g < :data:`TREND_DECAYING`, **settling** otherwise;
    **undetermined** with fewer than :data:`TREND_MIN_WINDOWS` windows in the last half;
    **interrupted** when the run was stopped from outside (``status == "interrupted"``).
    """
    if status == "interrupted":  # stopped from outside: no verdict
        return {"verdict": "interrupted", "t": None, "change": None, "windows": 0}
    t_div = _diverged_at(windows, status, failed_time, bound)
    if t_div is not None:
        return {"verdict": "diverged", "t": float(t_div), "change": None, "windows": 0}
    last = _last_half(windows, horizon)
    if len(last) < TREND_MIN_WINDOWS:
        return {"verdict": "undetermined", "t": None, "change": None, "windows": len(last)}
    mid = [0.5 * (w["from"] + w["to"]) for w in last]
    change = [math.exp(log_linear_rate(mid, [w["max_abs_e"][j] for w in last]) * horizon / 2)
              for j in range(2)]
    if max(change) > TREND_GROWING:
        verdict = "growing"
    elif max(change) < TREND_DECAYING:
        verdict = "decaying"
    else:
        verdict = "settling"
    return {"verdict": verdict, "t": None, "change": change, "windows": len(last),
            "first": last[0]["max_abs_e"], "last": last[-1]["max_abs_e"],
            "first_window": [last[0]["from"], last[0]["to"]],
            "last_window": [last[-1]["from"], last[-1]["to"]]}


def estimate_trend(windows: list[dict], horizon: float, status: str = "ok", failed_time=None,
                   bound: float = BOUND) -> dict:
    """Whether each adaptive estimate is bounded or growing over the last half.

    Compares |x| at the end of the last window with |x| at the end of the last window that ends
    at or before horizon/2: **growing** when the ratio exceeds :data:`TREND_GROWING`, else
    **bounded**; **diverged** as in :func:`error_trend`. ``verdict`` is growing when any
    estimate grows; ``{}`` estimates (a baseline adapts nothing) give ``"none"``.
    """
    names = list(windows[0]["estimates"]) if windows else []
    if status == "interrupted":
        return {"verdict": "interrupted", "estimates": {}}
    if not names:
        return {"verdict": "none", "estimates": {}}
    t_div = _diverged_at(windows, status, failed_time, bound)
    if t_div is not None:
        return {"verdict": "diverged", "t": float(t_div), "estimates": {}}
    before = [w for w in windows if w["to"] <= horizon / 2 + 1e-9]
    if not before or len(_last_half(windows, horizon)) < TREND_MIN_WINDOWS:
        return {"verdict": "undetermined", "estimates": {}}
    out = {}
    for name in names:
        a, b = before[-1]["estimates"][name], windows[-1]["estimates"][name]
        ratio = abs(b) / abs(a) if abs(a) > 1e-12 else (1.0 if abs(b) <= 1e-12 else math.inf)
        out[name] = {"half": a, "end": b, "ratio": ratio,
                     "verdict": "growing" if ratio > TREND_GROWING else "bounded"}
    verdict = "growing" if any(v["verdict"] == "growing" for v in out.values()) else "bounded"
    return {"verdict": verdict, "t_half": before[-1]["to"], "estimates": out}


# "tracks": what a user reads as "the controller does its job" (not the theorems' "bounded")

#: Default tolerance (rad) on the late tracking error for :func:`tracks`: max |e_i| over
#: t ≥ t_from at most 0.2 rad (about 11°) on both joints. The paper's controllers at 1 and
#: 10 kHz stay below 0.14 rad, the PD and computed-torque baselines near 0.1 rad; a loop past
#: 0.2 rad has lost the trajectory.
TRACK_E_TOL = 0.2
#: Default torque limit (N·m) for :func:`tracks`: max |τ_i| over the whole run at most
#: 100 N·m on both joints, about twice the largest transient torque (47 N·m) of the paper's
#: controllers at 10 kHz on the sec. 4 scenario, for an arm of 2 kg and 0.85 kg links.
TRACK_TAU_LIMIT = 100.0


def tracks(result, t_from: float | None = T_FROM, e_tol: float = TRACK_E_TOL,
           tau_limit: float = TRACK_TAU_LIMIT) -> bool:
    """True when the run completed, max |e_i| over t ≥ t_from is at most ``e_tol`` (rad)
    and max |τ_i| over the whole run at most ``tau_limit`` (N·m), on both joints.

    "Bounded" (:func:`is_bounded`) is the theorems' notion — nothing escapes to infinity —
    and holds for loops that miss the trajectory by radians with kilo-newton-metre torques;
    "tracks" is the engineering one.
    """
    return bool(tracks_report(result, t_from, e_tol, tau_limit)["tracks"])


def tracks_report(result, t_from: float | None = T_FROM, e_tol: float = TRACK_E_TOL,
                  tau_limit: float = TRACK_TAU_LIMIT) -> dict:
    """:func:`tracks` with its evidence: the late max |e| and max |τ| per joint, the limits,
    and why it failed (empty when it tracks)."""
    e = max_abs_error(result, t_from) if result.ok else [math.nan] * 2
    tau = max_abs_torque(result, None) if len(result.t) else [math.nan] * 2
    why = []
    if not result.ok:
        why.append(f"run stopped: {result.status}")
    elif not all(math.isfinite(v) and v <= e_tol for v in e):
        why.append(f"max |e| {max(e):.3g} rad > {e_tol:g} rad")
    if result.ok and not all(math.isfinite(v) and v <= tau_limit for v in tau):
        why.append(f"max |tau| {max(tau):.3g} N·m > {tau_limit:g} N·m")
    return {"tracks": not why, "max_abs_e": e, "max_abs_tau": tau, "e_tol": float(e_tol),
            "tau_limit": float(tau_limit), "why_not": "; ".join(why)}


def tracks_row(max_abs_e, max_abs_tau, ok: bool = True, e_tol: float = TRACK_E_TOL,
               tau_limit: float = TRACK_TAU_LIMIT) -> bool:
    """:func:`tracks` from already computed per-joint metrics (a sweep table's row)."""
    vals = [float(v) for v in max_abs_e], [float(v) for v in max_abs_tau]
    return bool(ok and all(math.isfinite(v) and v <= e_tol for v in vals[0])
                and all(math.isfinite(v) and v <= tau_limit for v in vals[1]))
