"""Metrics, verdicts and sweep columns on inputs whose answers are known in closed form.

Every function of ``armctl.metrics`` runs on synthetic signals (a small fake result object
with the attributes the metrics read): the RMS of a sinusoid is A/√2, the total variation of a
square wave is 2A per half period, the window maxima of a ramp are its values at the window
ends, bound fractions of a constructed μ and âφ are the fraction chosen. ``report.evaluate_claims``
gets constructed summaries with one held and one not-held case per claim. Each metric column
of a sweep row is recomputed here from the run's arrays with NumPy, not through metrics.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from armctl import metrics as M
from armctl import report


class Fake:
    """The attributes the metrics read, on a uniform time grid."""

    def __init__(self, t, error=None, tau=None, mu=None, internals=None, controller="fv",
                 status="ok", n_adaptive=2, dt=None):
        self.t = np.asarray(t, float)
        n = len(self.t)
        self.error = np.zeros((n, 2)) if error is None else np.asarray(error, float)
        self.tau = np.zeros((n, 2)) if tau is None else np.asarray(tau, float)
        self.mu = np.zeros((n, 2)) if mu is None else np.asarray(mu, float)
        self.internals = internals or {}
        self.controller = controller
        self.implementation = "reference"
        self.status = status
        self.failed_step = -1 if status == "ok" else 3
        self.wall_time = 0.5
        self.n_adaptive_parameters = n_adaptive
        step = dt if dt is not None else (self.t[1] - self.t[0] if n > 1 else 1.0)
        self.config = {"dt": step, "duration": float(self.t[-1]) if n else 0.0, "n_nodes": 7}

    @property
    def ok(self):
        return self.status == "ok"

    def signals(self):
        out = {"error": self.error, "tau": self.tau, "mu": self.mu}
        out.update(self.internals)
        return out


def grid(duration=20.0, dt=1e-3):
    return np.arange(round(duration / dt) + 1) * dt


# --- tracking precision ---------------------------------------------------------------------
def test_rms_of_a_sinusoid_is_amplitude_over_sqrt2():
    t = grid()
    e = np.stack([0.3 * np.sin(2 * np.pi * t), 0.1 * np.cos(2 * np.pi * 0.5 * t)], axis=1)
    r = Fake(t, error=e)
    # t ≥ 10 s holds 10 whole periods (+ one sample): RMS A/√2 to O(dt)
    rms = M.rms_error(r)
    assert rms[0] == pytest.approx(0.3 / math.sqrt(2), rel=1e-3)
    assert rms[1] == pytest.approx(0.1 / math.sqrt(2), rel=1e-3)
    # mean |e| would be 2A/π = 0.19 for A = 0.3, not 0.212
    assert rms[0] > 0.21
    assert M.max_abs_error(r) == pytest.approx([0.3, 0.1], rel=1e-6)


def test_max_abs_error_sees_negative_peaks_and_only_the_window():
    t = grid()
    e = np.zeros((len(t), 2))
    e[t < 10 - 1e-9] = 5.0  # before the window: ignored
    e[np.argmin(abs(t - 12.0)), 0] = -0.7  # a negative peak inside it
    e[np.argmin(abs(t - 10.0)), 1] = 0.2  # exactly at t = t_from: inside
    r = Fake(t, error=e)
    assert M.max_abs_error(r) == [0.7, 0.2]
    assert M.max_abs_error(r, t_from=None) == [5.0, 5.0]
    assert all(math.isnan(x) for x in M.max_abs_error(r, t_from=50.0))
    assert all(math.isnan(x) for x in M.rms_error(r, t_from=50.0))


def test_max_abs_torque_whole_run_and_steady():
    t = grid()
    tau = np.stack([np.where(t < 1, -40.0, 3.0), np.where(t > 15, 7.0, -2.0)], axis=1)
    r = Fake(t, tau=tau)
    assert M.max_abs_torque(r) == [40.0, 7.0]
    assert M.max_abs_torque(r, 10.0) == [3.0, 7.0]


def test_total_variation_rate_of_a_square_wave():
    # square wave of amplitude A, period P: each half period adds a jump of 2A, so the total
    # variation per second is 2A · 2/P = 4A/P (per second of duration, not per sample).
    dt, A, P = 1e-3, 2.5, 0.5
    t = grid(20.0, dt)
    sq = A * np.sign(np.sin(2 * np.pi * (t + dt / 2) / P))
    tau = np.stack([sq, 0.5 * sq], axis=1)
    rate = M.torque_variation_rate(Fake(t, tau=tau))
    assert rate[0] == pytest.approx(4 * A / P, rel=0.01)
    assert rate[1] == pytest.approx(2 * A / P, rel=0.01)
    # a smooth sinusoid: TV per second = 4 A f
    s = np.stack([A * np.sin(2 * np.pi * t), np.zeros_like(t)], axis=1)
    assert M.torque_variation_rate(Fake(t, tau=s))[0] == pytest.approx(4 * A, rel=1e-3)
    assert all(math.isnan(x) for x in M.torque_variation_rate(Fake(t, tau=s), t_from=20.0))


# --- estimates, boundedness -----------------------------------------------------------------
def test_final_estimates_and_max_abs_signal():
    t = grid(2.0)
    fv = Fake(t, internals={"a_hat": 1 + t, "theta_hat": 2 * t, "phi": np.ones_like(t)})
    assert M.final_estimates(fv) == {"a_hat": 3.0, "theta_hat": 4.0}
    bs = Fake(t, controller="backstepping",
              internals={"theta_hat": -t, "W_norm": 0.5 * t})
    assert M.final_estimates(bs) == {"theta_hat": -2.0, "W_norm": 1.0}
    assert M.final_estimates(Fake(t, controller="pd")) == {}
    tau = np.zeros((len(t), 2))
    tau[5, 1] = -123.0
    assert M.max_abs_signal(Fake(t, tau=tau, internals={"x": np.full_like(t, 9.0)})) == 123.0


def test_is_bounded_uses_magnitudes_and_finiteness():
    t = grid(1.0)
    e = np.zeros((len(t), 2))
    assert M.is_bounded(Fake(t, error=e))
    e[3, 0] = -2e6  # a huge negative value is unbounded too
    assert not M.is_bounded(Fake(t, error=e))
    e[3, 0] = -9e5
    assert M.is_bounded(Fake(t, error=e))
    assert not M.is_bounded(Fake(t, error=e), bound=8e5)
    e[4, 1] = math.nan
    assert not M.is_bounded(Fake(t, error=e))
    assert not M.is_bounded(Fake(t, internals={"a_hat": np.full_like(t, math.inf)}))
    assert not M.is_bounded(Fake(t, status="diverged"))


# --- convergence windows --------------------------------------------------------------------
def test_window_maxima_of_a_ramp_and_their_boundaries():
    t = grid(20.0)
    e = np.stack([t, -0.5 * t], axis=1)  # |e| grows: each window's max is at its right end
    w = M.window_max_error(Fake(t, error=e))
    assert [(x["from"], x["to"]) for x in w] == [(0, 5), (5, 10), (10, 15), (15, 20)]
    # windows are [0, 5), [5, 10), ... and the last one is closed: [15, 20]
    for x in w[:-1]:
        assert x["max_abs_e"][0] == pytest.approx(x["to"] - 1e-3, abs=1e-12)
        assert x["max_abs_e"][1] == pytest.approx(0.5 * (x["to"] - 1e-3), abs=1e-12)
    assert w[-1]["max_abs_e"] == pytest.approx([20.0, 10.0])
    # a falling ramp: each window's max at its left end (the sample at t = from is included)
    f = M.window_max_error(Fake(t, error=np.stack([20 - t, 20 - t], axis=1)))
    assert [x["max_abs_e"][0] for x in f] == pytest.approx([20, 15, 10, 5])
    assert M.error_decreasing(f)
    assert not M.error_decreasing(w)
    assert M.window_max_error(Fake(t, error=e), window=8.0)[-1]["to"] == 20.0
    assert len(M.window_max_error(Fake(t, error=e), window=8.0)) == 3


def test_error_decreasing_skips_the_transient_and_needs_strict_decrease():
    def ws(peaks):
        return [{"max_abs_e": [p, 0.0]} for p in peaks]

    assert M.error_decreasing(ws([100, 3, 2, 1]))
    assert M.error_decreasing(ws([0.1, 3, 2, 1]))  # first window ignored
    assert not M.error_decreasing(ws([100, 3, 3, 1]))  # equal is not decreasing
    assert not M.error_decreasing(ws([100, 1, 2]))
    assert not M.error_decreasing(ws([100, 1]))  # one window after the skip: no evidence
    assert M.error_decreasing(ws([3, 2]), skip=0)


def test_estimate_changes_and_growth_falling():
    t = grid(20.0)
    sq = np.sqrt(t)  # √t: grows by √5, √10−√5, ... per 5 s window: falling
    lin = 0.3 * t  # constant growth 1.5 per window: not falling
    r = Fake(t, internals={"a_hat": sq, "theta_hat": lin})
    ch = M.estimate_changes(r)
    edges = np.array([0, 5, 10, 15, 20.0])
    assert ch["a_hat"] == pytest.approx(np.diff(np.sqrt(edges)), rel=1e-9)
    assert ch["theta_hat"] == pytest.approx([1.5] * 4, rel=1e-9)
    assert not M.growth_falling(ch)
    assert M.growth_falling({"a_hat": ch["a_hat"]})
    assert not M.growth_falling({})
    assert not M.growth_falling({"a_hat": [1.0]})
    # an estimate pulled back (leakage, projection) is not growing: shrinking by less and less,
    # or not changing at all, counts as settled; a rising growth never does
    assert M.growth_falling({"a_hat": [-0.2, -0.1]})
    assert M.growth_falling({"a_hat": [0.5, 0.0]})
    assert M.growth_falling({"a_hat": [0.0, 0.0]})
    assert not M.growth_falling({"a_hat": [-0.1, 0.05]})
    # a window that ends before the last sample gets a last, shorter window
    assert len(M.estimate_changes(Fake(grid(12.0), internals={"a_hat": grid(12.0),
                                                              "theta_hat": grid(12.0)}))
               ["a_hat"]) == 3


# --- network approximation and the Fig. 12 bound ------------------------------------------
def test_nn_approximation_rms():
    t = grid(20.0)
    mu = np.stack([2 * np.sin(2 * np.pi * t), np.full_like(t, 3.0)], axis=1)
    est = np.stack([1.5 * np.sin(2 * np.pi * t), np.full_like(t, 2.0)], axis=1)
    r = Fake(t, mu=mu, controller="backstepping", internals={"nn_output": est})
    a = M.nn_approximation(r)
    assert a["mu_rms"] == pytest.approx([2 / math.sqrt(2), 3.0], rel=1e-3)
    assert a["error_rms"] == pytest.approx([0.5 / math.sqrt(2), 1.0], rel=1e-3)
    assert M.nn_approximation(Fake(t)) == {}


def test_bound_fraction_of_constructed_mu_and_a_phi():
    t = grid(20.0)
    n = len(t)
    mu = np.zeros((n, 2))
    mu[:, 0], mu[:, 1] = 3.0, 4.0  # ‖μ̄‖ = 5
    a_phi = np.full(n, 6.0)
    steady = t >= 10 - 1e-9
    idx = np.flatnonzero(steady)
    a_phi[idx[: len(idx) // 4]] = 4.0  # violated on the first quarter of the window
    a_phi[~steady] = 0.0  # before the window: ignored
    r = Fake(t, mu=mu, internals={"a_phi": a_phi})
    assert M.bound_fraction(r) == pytest.approx(1 - (len(idx) // 4) / len(idx), abs=1e-12)
    a_phi[:] = 5.0  # equality counts as within the bound (‖μ̄‖ ≤ âφ)
    assert M.bound_fraction(Fake(t, mu=mu, internals={"a_phi": a_phi})) == 1.0
    a_phi[:] = 4.999
    assert M.bound_fraction(Fake(t, mu=mu, internals={"a_phi": a_phi})) == 0.0
    assert math.isnan(M.bound_fraction(Fake(t, mu=mu)))


def test_summarize_gathers_the_same_numbers():
    t = grid(20.0)
    e = np.stack([0.3 * np.sin(2 * np.pi * t), 20 - t], axis=1)
    r = Fake(t, error=e, mu=np.ones((len(t), 2)),
             internals={"a_phi": np.full(len(t), 2.0), "a_hat": 1 + t, "theta_hat": t})
    s = M.summarize(r)
    assert s["rms_e"][0] == pytest.approx(0.3 / math.sqrt(2), rel=1e-3)
    assert s["max_abs_e"][1] == pytest.approx(10.0)
    assert s["mu_bar_le_a_phi_fraction"] == 1.0
    assert s["rate_hz"] == pytest.approx(1000.0)
    assert s["final_estimates"] == {"a_hat": 21.0, "theta_hat": 20.0}
    assert s["bounded"] is True
    assert len(s["windows"]) == 4


# ============================================================================================
# evaluate_claims on constructed summaries: a held and a not-held case for each claim
# ============================================================================================
def run(controller, *, e=(0.01, 0.01), rms=(0.005, 0.005), bounded=True, windows=(4, 3, 2, 1),
        changes=None, frac=1.0, nn=((1.0, 1.0), (2.0, 2.0)), rate=1000.0, n_adapt=2,
        status=None):
    if status is None:
        status = "ok" if bounded else "diverged"
    r = {"controller": controller, "rate_hz": rate, "status": status,
         "t_from": 10.0, "max_abs_e": list(e), "rms_e": list(rms), "max_abs_tau": [1.0, 1.0],
         "max_abs_tau_steady": [1.0, 1.0], "tau_variation_per_s": [1.0, 1.0],
         "max_abs_signal": 10.0 if bounded else 1e9, "bounded": bounded,
         "windows": [{"from": 5 * i, "to": 5 * i + 5, "max_abs_e": [w, 0.0]}
                     for i, w in enumerate(windows)],
         "error_decreasing": M.error_decreasing(
             [{"max_abs_e": [w, 0.0]} for w in windows]),
         "estimate_changes": changes if changes is not None else {"a_hat": [4, 3, 2, 1]},
         "final_estimates": {"a_hat": 1.0}, "n_adaptive_parameters": n_adapt, "n_nodes": 7,
         "wall_time_s": 0.1}
    if controller == "backstepping":
        r["nn_approximation"] = {"error_rms": list(nn[0]), "mu_rms": list(nn[1])}
    if controller == "fv":
        r["mu_bar_le_a_phi_fraction"] = frac
    return r


def timing(fv_ns, bs_ns):
    return {k: {"median_ns": float(np.median(v)), "samples_ns": list(v), "n_steps": 1000,
                "method": "test", "repeats": len(v)}
            for k, v in (("fv", fv_ns), ("backstepping", bs_ns))}


def verdicts(bs, fv, tm=None):
    summary = {"runs": {"bs": bs, "fv": fv}, "timing": tm or timing([1, 1, 1], [2, 2, 2])}
    return {c["id"]: c["verdicts"]["1 kHz"]["held"] for c in report.evaluate_claims(summary)}


def test_claims_all_held_on_a_good_summary():
    v = verdicts(run("backstepping", e=(0.02, 0.02), rms=(0.01, 0.01), n_adapt=15),
                 run("fv"), timing([50, 51, 52, 53], [70, 71, 72, 73]))
    assert v == {"theorem1": True, "fig6": True, "theorem2": True, "theorem2_estimates": True,
                 "remark1": True, "remark2": True, "fig12": True}


@pytest.mark.parametrize("claim, bs_kw, fv_kw, tm", [
    ("theorem1", {"bounded": False}, {}, None),
    ("theorem1", {"bounded": False, "status": "ok"}, {}, None),  # completed, signals > 1e6
    ("fig6", {"nn": ((2.0, 1.0), (2.0, 2.0))}, {}, None),  # error RMS not below μ RMS, joint 1
    ("theorem2", {}, {"windows": (4, 3, 3.5, 1)}, None),  # the error rises from 10 to 15 s
    ("theorem2", {}, {"bounded": False}, None),
    ("theorem2_estimates", {}, {"changes": {"a_hat": [1, 2, 3, 4]}}, None),
    ("theorem2_estimates", {}, {"changes": {"a_hat": [4, 3, 2, 1], "theta_hat": [1, 1, 1, 1]}},
     None),
    ("remark1", {"e": (0.02, 0.001)}, {}, None),  # FV worse on joint 2
    ("remark1", {"rms": (0.001, 0.02)}, {}, None),  # FV's RMS worse on joint 1
    ("remark2", {}, {}, ([60, 70, 80, 90], [65, 75, 85, 95])),  # quartiles overlap
    ("remark2", {"n_adapt": 2}, {"n_adapt": 2}, ([50, 51, 52], [70, 71, 72])),  # same count
    ("fig12", {}, {"frac": 0.9999}, None),
])
def test_each_claim_not_held(claim, bs_kw, fv_kw, tm):
    bs = {"e": (0.02, 0.02), "rms": (0.01, 0.01), "n_adapt": 15, **bs_kw}
    v = verdicts(run("backstepping", **bs), run("fv", **fv_kw),
                 timing(*tm) if tm else timing([50, 51, 52, 53], [70, 71, 72, 73]))
    assert v[claim] is False
    others = {k: x for k, x in v.items() if k != claim}
    # only the claim under test changes (a bounded=False also sinks theorem2's estimates)
    for k, x in others.items():
        if not (claim in ("theorem1", "theorem2") and k in ("theorem2", "theorem2_estimates")):
            assert x is True, k


def test_claims_without_data_are_none():
    summary = {"runs": {"fv": run("fv")}, "timing": {}}
    v = {c["id"]: c["verdicts"]["1 kHz"]["held"] for c in report.evaluate_claims(summary)}
    assert v["theorem1"] is None and v["remark1"] is None and v["remark2"] is None
    assert v["theorem2"] is True and v["fig12"] is True


# ============================================================================================
# Every metric column of a sweep row, recomputed from the run's arrays
# ============================================================================================
@pytest.mark.parametrize("controller", ["pd", "fv"])
def test_sweep_row_columns_recomputed_independently(controller):
    from armctl import simulate
    from armctl import sweep as SW

    study = SW.Study(controllers=(controller,), duration=2.0, implementation="reference",
                     parameters={"rate_hz": 1000.0})
    runs = SW.build_runs(study)
    assert len(runs) == 1
    sd = study.as_dict()
    row = SW.run_one(runs[0], sd)
    kw = SW._simulate_kwargs(runs[0], sd)
    r = simulate(controller, **kw)
    tf = sd["t_from"]
    assert tf == 1.0  # half of a 2 s run
    m = r.t >= tf - 1e-9
    e, tau = r.q - r.xd, r.tau
    expect = {
        "max_abs_e1": abs(e[m, 0]).max(), "max_abs_e2": abs(e[m, 1]).max(),
        "rms_e1": math.sqrt((e[m, 0] ** 2).mean()), "rms_e2": math.sqrt((e[m, 1] ** 2).mean()),
        "max_abs_tau1": abs(tau[:, 0]).max(), "max_abs_tau2": abs(tau[:, 1]).max(),
        "max_abs_tau_steady1": abs(tau[m, 0]).max(), "max_abs_tau_steady2": abs(tau[m, 1]).max(),
        "tau_tv1": abs(np.diff(tau[m, 0])).sum() / (r.t[m][-1] - r.t[m][0]),
        "tau_tv2": abs(np.diff(tau[m, 1])).sum() / (r.t[m][-1] - r.t[m][0]),
        "max_abs_e_all": abs(e[m]).max(), "max_abs_tau_all": abs(tau).max(),  # every joint
    }
    for k, v in expect.items():
        assert row[k] == pytest.approx(v, rel=1e-12), k
    assert row["bounded"] is True and row["status"] == "ok"
    assert set(expect) == set(SW.METRICS)
    # the other columns: identity, the run's parameters, the status fields
    assert (row["run_id"], row["draw"], row["controller"]) == (0, 0, controller)
    assert row["seed"] == runs[0]["seed"]
    for name, default in SW.PARAMETERS.items():
        assert row[name] == default, name  # nothing swept but the rate, which is its default
    assert row["failed_step"] == -1 and math.isnan(row["failed_time"]) and row["message"] == ""
    assert set(row) == set(SW.COLUMNS)
