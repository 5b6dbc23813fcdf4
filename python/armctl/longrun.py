"""Long-horizon runs: every controller over minutes of simulated time, summarised per window.

A closed loop at 10 kHz over 120 s has 1.2 M samples of some 30 signals; the verdicts and the
figure need only a few numbers per window. :func:`run_long` therefore runs the compiled core
segment by segment (``armctl_core.simulate_segment`` with a ``SimCursor``; the rows of all
segments are bit-identical to one ``simulate`` over the whole horizon) and folds each segment
into a :class:`WindowAccumulator` before the next one is computed, so memory stays at one
segment (:data:`SEGMENT_ROWS` samples) whatever the horizon.

Per window of :data:`WINDOW` seconds it keeps: the sample count, max |e| and Σe² per joint
(RMS e), max |τ| per joint, min and max ‖ω‖ (the exosystem state), the largest magnitude of any
recorded signal, the adaptive estimates at the window's last sample, and the sums behind the
paper's Fig. 6 (RMS of μ and of μ − ŴᵀS) and Fig. 12 (fraction of samples with ‖μ̄‖ ≤ âφ).
Per :data:`ENVELOPE_BIN` seconds it keeps max |e| per joint: the envelope the figure draws.
The trend verdicts over these windows are :func:`armctl.metrics.error_trend` and
:func:`armctl.metrics.estimate_trend`.

Two disturbance cases are run: the paper's exosystem (eigenvalues −0.5, −0.1, so F ω decays
and only f_d persists) and a persistent one, M_exo = [[0, ω], [−ω, 0]] with ω =
:data:`PERSISTENT_OMEGA`, the paper's F and ω(0): ω(t) rotates with constant norm, and F ω keeps
the paper's initial amplitude (F ω(0) = [30, 11] N·m) for ever.
"""

from __future__ import annotations

import math
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from armctl import metrics
from armctl.simulation import SIGNALS  # the plant signals; the rest are internals

#: Width of the verdict windows (s). At least one period (2π s) of everything that drives the
#: loop periodically (x_d, f_d and the persistent exosystem all at 1 rad/s), so a periodic
#: steady state gives the same max |e| in every window instead of a beat.
WINDOW = 10.0
#: Width of the envelope bins of the figure (s).
ENVELOPE_BIN = 0.5
#: Samples per segment: bounds the memory of a run (about 0.5 MB of rows), whatever the rate.
SEGMENT_ROWS = 2048
#: Default long horizon (s) of ``armctl paper``.
LONG_HORIZON = 120.0
#: Shortest long horizon (s): the trend fit needs at least 3 windows in the last half.
MIN_LONG_HORIZON = 6 * WINDOW
#: Frequency (rad/s) of the persistent exosystem M_exo = [[0, ω], [−ω, 0]]: the frequency of the
#: paper's x_d and f_d, so the persistent disturbance acts on the same time scale as everything
#: else in the scenario, and its period 2π s fits inside every verdict window.
PERSISTENT_OMEGA = 1.0

#: The two disturbance cases: name -> (description, overrides of ``armctl.simulate``'s
#: ``disturbance``).
CASES = {
    "paper": ("the paper's exosystem M_exo = diag(−0.5, −0.1): F ω decays, only f_d persists",
              {}),
    "persistent": (f"a persistent exosystem M_exo = [[0, {PERSISTENT_OMEGA:g}], "
                   f"[−{PERSISTENT_OMEGA:g}, 0]] (eigenvalues ±{PERSISTENT_OMEGA:g}i): F ω "
                   "oscillates with constant amplitude, with the paper's F and ω(0)",
                   {"Mexo": [[0.0, PERSISTENT_OMEGA], [-PERSISTENT_OMEGA, 0.0]]}),
}

#: The runs of the long-horizon study: (name, controller, dt, hardened).
RUNS = (
    ("backstepping_10kHz", "backstepping", 1e-4, False),
    ("backstepping_1kHz", "backstepping", 1e-3, False),
    ("fv_10kHz", "fv", 1e-4, False),
    ("fv_1kHz", "fv", 1e-3, False),
    ("fv_hardened_1kHz", "fv", 1e-3, True),
    ("pd_1kHz", "pd", 1e-3, False),
    ("computed_torque_1kHz", "computed_torque", 1e-3, False),
)

#: The plant and reference signals a long run records after its prefix (``record=`` of
#: ``armctl_core.simulate_segment``), besides every internal of the controller: what the
#: windows need (e = q − x_d, τ, ‖ω‖, μ for Figs. 6 and 12, the estimates, ŴᵀS and âφ
#: among the internals). q̇, ẋ_d, ẍ_d and f are neither stored nor (f) computed; q̇ enters the
#: largest |signal| through the internals (ė, s for FV; z2 for backstepping).
RECORD = ("t", "q", "omega", "xd", "tau", "mu", "internals")

#: Adaptive estimates tracked per controller (the names of the controllers' internals).
ESTIMATES = {"backstepping": ("theta_hat", "W_norm"), "fv": ("a_hat", "theta_hat")}


def _row_norm(x) -> np.ndarray:
    """‖x_k‖ of every row: ``np.linalg.norm(x, axis=1)`` (the same sums, so the same bits)
    without its checks."""
    x = np.asarray(x, dtype=float)
    return np.sqrt(np.add.reduce(x * x, axis=1))


class WindowAccumulator:
    """Folds consecutive segments of one run into per-window summaries.

    Windows are [0, w), [w, 2w), ... with the run's final sample t = duration counted in the
    last window (as :func:`armctl.metrics.window_max_error` does); envelope bins likewise with
    width ``bin``. Segments must come in time order; they may split windows anywhere. Feeding
    a run in one piece or in any number of segments gives the same summaries.
    """

    def __init__(self, duration: float, window: float = WINDOW, bin: float = ENVELOPE_BIN,
                 estimates=()):
        if not (math.isfinite(duration) and duration > 0):
            raise ValueError(f"duration: must be > 0, got {duration}")
        if not (math.isfinite(window) and window > 0):
            raise ValueError(f"window: must be > 0, got {window}")
        if not (math.isfinite(bin) and bin > 0):
            raise ValueError(f"bin: must be > 0, got {bin}")
        self.duration, self.window, self.bin = float(duration), float(window), float(bin)
        self.estimates = tuple(estimates)
        self.n_windows = max(1, math.ceil(duration / window - 1e-9))
        self.n_bins = max(1, math.ceil(duration / bin - 1e-9))
        nw, nb = self.n_windows, self.n_bins
        self.count = np.zeros(nw, dtype=np.int64)
        self.max_e = np.zeros((nw, 2))
        self.sum_e2 = np.zeros((nw, 2))
        self.max_tau = np.zeros((nw, 2))
        self.omega_min = np.full(nw, np.inf)
        self.omega_max = np.zeros(nw)
        self.max_signal = np.zeros(nw)
        self.finite = np.ones(nw, dtype=bool)
        self.est = {name: np.full(nw, np.nan) for name in self.estimates}
        self.sum_mu2 = np.zeros((nw, 2))
        self.sum_nn_err2 = np.zeros((nw, 2))
        self.n_bound_ok = np.zeros(nw, dtype=np.int64)
        self.has_nn = self.has_bound = False
        self.env_count = np.zeros(nb, dtype=np.int64)
        self.env_max_e = np.zeros((nb, 2))
        self.last_t = -math.inf

    def _index(self, t: np.ndarray, width: float, n: int) -> np.ndarray:
        return np.minimum(np.floor(t / width + 1e-9).astype(np.int64), n - 1)

    @staticmethod
    def _runs(idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Where each run of equal window indices starts, and the row after each one ends."""
        starts = np.concatenate(([0], np.flatnonzero(idx[1:] != idx[:-1]) + 1))
        return starts, np.append(starts[1:], len(idx))

    def add(self, t, error, tau, omega=None, signals=None, internals=None, mu=None) -> None:
        """Folds one segment: ``t`` (m,), ``error`` = q − x_d and ``tau`` (m, 2), ``omega``
        (m, 2) or None; ``signals``: every recorded array of the segment (for the largest
        magnitude; default error and tau); ``internals``: the controller's internals by name
        (estimates, ``nn_output``, ``a_phi``); ``mu``: the true lumped uncertainty (m, 2)."""
        t = np.asarray(t, dtype=float)
        if not len(t):
            return
        if t[0] <= self.last_t:
            raise ValueError("segments must come in time order")
        self.last_t = float(t[-1])
        e = np.abs(np.asarray(error, dtype=float))
        tau = np.abs(np.asarray(tau, dtype=float))
        idx = self._index(t, self.window, self.n_windows)
        starts, stops = self._runs(idx)
        w = idx[starts]
        self.count[w] += stops - starts
        self.max_e[w] = np.maximum(self.max_e[w], np.maximum.reduceat(e, starts, axis=0))
        self.sum_e2[w] += np.add.reduceat(e * e, starts, axis=0)
        self.max_tau[w] = np.maximum(self.max_tau[w], np.maximum.reduceat(tau, starts, axis=0))
        if omega is not None:
            norm = _row_norm(omega)
            self.omega_min[w] = np.minimum(self.omega_min[w], np.minimum.reduceat(norm, starts))
            self.omega_max[w] = np.maximum(self.omega_max[w], np.maximum.reduceat(norm, starts))
        # largest |signal| per window: max and −min of every signal side by side (one
        # reduction per window, not one per signal); NaN propagates into the peak and marks
        # the window non-finite
        columns = np.concatenate([np.asarray(a, dtype=float).reshape(len(t), -1) for a in
                                  (signals or {"e": e, "tau": tau}).values()], axis=1)
        peaks = np.maximum(np.maximum.reduceat(columns, starts, axis=0).max(axis=1),
                           -np.minimum.reduceat(columns, starts, axis=0).min(axis=1))
        finite = np.isfinite(peaks)
        self.finite[w[~finite]] = False
        self.max_signal[w[finite]] = np.maximum(self.max_signal[w[finite]], peaks[finite])
        internals = internals or {}
        ends = stops - 1
        for name in self.estimates:
            if name in internals:
                self.est[name][w] = np.asarray(internals[name], dtype=float)[ends]
        if mu is not None:
            mu = np.asarray(mu, dtype=float)
            if "nn_output" in internals:
                self.has_nn = True
                err = mu - np.asarray(internals["nn_output"], dtype=float)
                self.sum_mu2[w] += np.add.reduceat(mu * mu, starts, axis=0)
                self.sum_nn_err2[w] += np.add.reduceat(err * err, starts, axis=0)
            if "a_phi" in internals:
                self.has_bound = True
                ok = _row_norm(mu) <= np.asarray(internals["a_phi"], dtype=float)
                self.n_bound_ok[w] += np.add.reduceat(ok.astype(np.int64), starts)
        b = self._index(t, self.bin, self.n_bins)
        bstarts, bstops = self._runs(b)
        bw = b[bstarts]
        self.env_count[bw] += bstops - bstarts
        self.env_max_e[bw] = np.maximum(self.env_max_e[bw],
                                        np.maximum.reduceat(e, bstarts, axis=0))

    def windows(self) -> list[dict]:
        """The windows holding samples, in time order, as JSON-able dicts."""
        out = []
        for i in np.flatnonzero(self.count):
            n = int(self.count[i])
            w = {"from": float(i * self.window),
                 "to": float(min((i + 1) * self.window, self.duration)),
                 "n": n,
                 "max_abs_e": [float(x) for x in self.max_e[i]],
                 "rms_e": [float(x) for x in np.sqrt(self.sum_e2[i] / n)],
                 "sum_e2": [float(x) for x in self.sum_e2[i]],
                 "max_abs_tau": [float(x) for x in self.max_tau[i]],
                 "max_abs_signal": float(self.max_signal[i]) if self.finite[i] else math.inf,
                 "estimates": {k: float(v[i]) for k, v in self.est.items()}}
            if np.isfinite(self.omega_min[i]):
                w["omega_norm"] = [float(self.omega_min[i]), float(self.omega_max[i])]
            if self.has_nn:
                w["sum_mu2"] = [float(x) for x in self.sum_mu2[i]]
                w["sum_nn_err2"] = [float(x) for x in self.sum_nn_err2[i]]
            if self.has_bound:
                w["n_bound_ok"] = int(self.n_bound_ok[i])
            out.append(w)
        return out

    def envelope(self) -> dict:
        """max |e| per joint per envelope bin: bin start times (s) and values (rad)."""
        keep = np.flatnonzero(self.env_count)
        return {"bin": self.bin, "t": [float(i * self.bin) for i in keep],
                "max_abs_e": [[float(x) for x in self.env_max_e[i]] for i in keep]}


def span(windows: list[dict], t_from: float) -> dict:
    """Aggregates of the windows starting at or after ``t_from``: max |e|, RMS e, max |τ| per
    joint, and (when recorded) the RMS of μ and of μ − ŴᵀS, and the fraction of samples with
    ‖μ̄‖ ≤ âφ."""
    ws = [w for w in windows if w["from"] >= t_from - 1e-9]
    if not ws:
        return {}
    n = sum(w["n"] for w in ws)
    out = {"from": ws[0]["from"], "to": ws[-1]["to"], "n": n,
           "max_abs_e": [max(w["max_abs_e"][j] for w in ws) for j in range(2)],
           "rms_e": [math.sqrt(sum(w["sum_e2"][j] for w in ws) / n) for j in range(2)],
           "max_abs_tau": [max(w["max_abs_tau"][j] for w in ws) for j in range(2)]}
    if all("sum_mu2" in w for w in ws):
        out["mu_rms"] = [math.sqrt(sum(w["sum_mu2"][j] for w in ws) / n) for j in range(2)]
        out["nn_error_rms"] = [math.sqrt(sum(w["sum_nn_err2"][j] for w in ws) / n)
                               for j in range(2)]
    if all("n_bound_ok" in w for w in ws):
        out["bound_fraction"] = sum(w["n_bound_ok"] for w in ws) / n
    return out


def _probe_config(controller: str, dt: float, hardened: bool, disturbance: dict | None) -> dict:
    """The validated config of ``armctl.simulate``'s run with these options (a one-period
    probe: simulate() validates and merges the options)."""
    from armctl.simulation import simulate

    return dict(simulate(controller, dt=dt, duration=dt, hardened=hardened,
                         disturbance=disturbance).config)


def _objects_of(controller: str, config: dict, duration: float):
    """The core objects of the run of ``config`` (see :func:`_probe_config`) over
    ``duration`` s: ``(ctrl, arm, dist, ref, settings, n_adaptive)``."""
    import armctl_core as core

    from armctl.simulation import core_objects

    cfg = {**config, "duration": float(duration)}
    ctrl, arm, dist, ref, _, n_params = core_objects(controller, cfg, None, None,
                                                     cfg["initial"])
    settings = core.SimSettings(dt=cfg["dt"], substeps=cfg["substeps"], duration=duration,
                                q0=cfg["q0"], qd0=cfg["qd0"])
    return ctrl, arm, dist, ref, settings, n_params


def _core_setup(controller: str, dt: float, duration: float, hardened: bool,
                disturbance: dict | None):
    """The core objects of ``armctl.simulate``'s run with these options (validated by it)."""
    return _objects_of(controller, _probe_config(controller, dt, hardened, disturbance),
                       duration)


class LongRun:
    """One closed loop over ``duration`` s on the compiled core, advanced segment by segment
    and kept as window summaries (:class:`WindowAccumulator`).

    :meth:`prefix` runs the first ``seconds`` of the loop as one segment and returns them as
    the :class:`armctl.SimulationResult` that ``armctl.simulate`` gives for a run of
    ``seconds`` (bit for bit: sample k of the loop does not depend on the horizon, see
    ``armctl_core.simulate_segment``), so the paper's 20 s runs are the first 20 s of the long
    runs instead of separate simulations. :meth:`finish` runs the rest and returns the dict of
    :func:`run_long`. ``stop``: an optional ``threading.Event``; when set, the run ends after
    the current segment with status ``"interrupted"``.
    """

    def __init__(self, controller: str, dt: float, duration: float = LONG_HORIZON, *,
                 hardened: bool = False, disturbance: dict | None = None,
                 window: float = WINDOW, bin: float = ENVELOPE_BIN,
                 segment_rows: int = SEGMENT_ROWS, stop=None):
        import armctl_core as core

        self.config = _probe_config(controller, dt, hardened, disturbance)
        (self.ctrl, self.arm, self.dist, self.ref, self.settings,
         self.n_params) = _objects_of(controller, self.config, duration)
        self.controller, self.dt, self.duration = controller, dt, duration
        self.hardened, self.window, self.stop = hardened, window, stop
        self.acc = WindowAccumulator(duration, window, bin, ESTIMATES.get(controller, ()))
        self.cursor = core.SimCursor()
        self.segment_rows = int(segment_rows)
        self.status, self.failed_step = "ok", -1
        self.wall = 0.0
        self.pending = None  # rows computed but not folded yet (a partial chunk)
        self.whole = False  # a prefix over the whole horizon ran (see prefix)

    def _segment(self, max_rows: int, fold: bool = True, record=RECORD) -> dict:
        """Runs the next ``max_rows`` samples and folds them into the accumulator in the
        chunks a run of ``segment_rows``-row segments from t = 0 folds (rows k·segment_rows to
        (k + 1)·segment_rows − 1; a partial chunk waits for the next segment), so the window
        sums are the same to the last bit however the run was cut."""
        import armctl_core as core

        start = time.perf_counter()
        seg = core.simulate_segment(self.ctrl, self.cursor, max_rows, self.arm, self.dist,
                                    self.ref, self.settings, record=record)
        rows = {k: v for k, v in seg.items() if k not in ("status", "failed_step")}
        if self.pending:
            rows = {k: np.concatenate([self.pending[k], v]) for k, v in rows.items()}
        if seg["status"] != "ok":
            self.status, self.failed_step = seg["status"], int(seg["failed_step"])
        m = len(rows["t"]) if fold else 0
        done = self.cursor.done or self.status != "ok"
        lo = 0
        while lo < m:
            hi = lo + self.segment_rows
            if hi > m and not done:
                break
            self._fold({k: v[lo:hi] for k, v in rows.items()})
            lo = hi
        self.pending = {k: v[lo:] for k, v in rows.items()} if lo < m else None
        self.wall += time.perf_counter() - start
        return seg

    def _fold(self, part: dict) -> None:
        """Folds one chunk of rows; its largest |signal| is taken over the signals of
        :data:`RECORD` (the same whatever the prefix recorded)."""
        internals = {k: v for k, v in part.items() if k not in SIGNALS}
        signals = {k: part[k] for k in RECORD if k in part}
        signals.update(internals)
        self.acc.add(part["t"], part["q"] - part["xd"], part["tau"], part["omega"], signals,
                     internals, part["mu"])

    def prefix(self, seconds: float):
        """The first ``seconds`` of the run (samples 0 .. round(seconds / dt)), as the result
        of ``armctl.simulate`` over ``seconds`` with the same options. Call it first, once.
        A prefix over the whole horizon is the whole run: it is not folded into windows
        (nothing is left for :meth:`finish`, which then refuses)."""
        from armctl.simulation import SimulationResult

        if self.cursor.started:
            raise ValueError("prefix: must be the run's first segment")
        if not (isinstance(seconds, (int, float)) and 0 < seconds <= self.duration
                and round(seconds / self.dt) >= 1):
            raise ValueError(f"seconds: must be in [dt, {self.duration:g}], got {seconds!r}")
        n = int(round(seconds / self.dt))  # n_periods of a run of `seconds` (simulator.hpp)
        start = time.perf_counter()
        self.whole = n >= round(self.duration / self.dt)
        seg = self._segment(n + 1, fold=not self.whole, record=None)  # a whole result
        wall = time.perf_counter() - start
        internals = {k: np.asarray(v) for k, v in seg.items()
                     if k not in SIGNALS and k not in ("status", "failed_step")}
        return SimulationResult(
            controller=self.controller, implementation="core",
            config={**self.config, "duration": float(seconds)}, internals=internals,
            status=str(seg["status"]), failed_step=int(seg["failed_step"]), wall_time=wall,
            n_adaptive_parameters=self.n_params,
            **{name: np.asarray(seg[name]) for name in SIGNALS})

    def finish(self) -> dict:
        """Runs the rest of the horizon; returns the dict of :func:`run_long`."""
        if self.whole:
            raise ValueError("finish: the prefix was the whole run (nothing was folded)")
        while not self.cursor.done and self.status == "ok":
            if self.stop is not None and self.stop.is_set():
                self.status = "interrupted"
                break
            # after a prefix, the first segment completes the pending chunk (no more copies)
            self._segment(self.segment_rows - (len(self.pending["t"]) if self.pending else 0))
        if self.pending:  # interrupted: fold what was computed
            self._fold(self.pending)
            self.pending = None
        windows = self.acc.windows()
        failed_time = self.failed_step * self.dt if self.failed_step >= 0 else None
        status, duration = self.status, self.duration
        return {
            "controller": self.controller, "dt": self.dt, "rate_hz": 1.0 / self.dt,
            "hardened": self.hardened, "duration": duration, "window": self.window,
            "n_adaptive_parameters": self.n_params, "status": status,
            "failed_step": self.failed_step, "failed_time": failed_time,
            "windows": windows, "envelope": self.acc.envelope(),
            "error_trend": metrics.error_trend(windows, duration, status, failed_time),
            "estimate_trend": metrics.estimate_trend(windows, duration, status, failed_time),
            "wall_time_s": self.wall,
        }


def run_long(controller: str, dt: float, duration: float = LONG_HORIZON, *,
             hardened: bool = False, disturbance: dict | None = None, window: float = WINDOW,
             bin: float = ENVELOPE_BIN, segment_rows: int = SEGMENT_ROWS,
             stop=None) -> dict:
    """One closed loop over ``duration`` s on the compiled core, kept as window summaries.

    Returns a JSON-able dict: the run's settings, ``status`` and ``failed_time`` (s, or None),
    ``windows`` (see :class:`WindowAccumulator`), ``envelope``, ``error_trend`` and
    ``estimate_trend`` (:mod:`armctl.metrics`), and the wall time. ``stop``: an optional
    ``threading.Event``; when set, the run ends after the current segment with status
    ``"interrupted"``.
    """
    return LongRun(controller, dt, duration, hardened=hardened, disturbance=disturbance,
                   window=window, bin=bin, segment_rows=segment_rows, stop=stop).finish()


def run_study(duration: float = LONG_HORIZON, workers: int = 2, runs=RUNS,
              cases=tuple(CASES), progress=None, stop=None, started=None,
              short: float | None = None) -> dict:
    """Every run of :data:`RUNS` in every case of :data:`CASES` over ``duration`` s, on
    ``workers`` threads (the core releases the GIL in its loop). Returns
    ``{case: {run name: run_long(...)}}``. ``stop`` (a ``threading.Event``) ends every run
    after its current segment.

    ``started``: ``{(case, name): LongRun}`` of runs already advanced (by
    :meth:`LongRun.prefix`), continued here instead of run again from t = 0. ``short`` (s):
    every run not started gets its first ``short`` seconds summarised by
    :func:`armctl.metrics.summarize` (steady part from min(10 s, short / 2)) under the key
    ``"short"`` of its dict: the paper-horizon run, without simulating it again."""
    started = dict(started or {})
    jobs = [(case, name, controller, dt, hardened) for case in cases
            for name, controller, dt, hardened in runs]
    # longest first, so the two workers finish together
    jobs.sort(key=lambda j: -1.0 / j[3])

    def one(job):
        case, name, controller, dt, hardened = job
        lr = started.get((case, name))
        summary = None
        if lr is None:
            lr = LongRun(controller, dt, duration, hardened=hardened,
                         disturbance=CASES[case][1] or None, stop=stop)
            if short:
                summary = metrics.summarize(lr.prefix(short),
                                            t_from=min(metrics.T_FROM, short / 2))
        r = lr.finish()
        if summary is not None:
            r["short"] = summary
        if progress:
            progress(f"      long run {case}/{name}: {r['status']}, "
                     f"{r['error_trend']['verdict']} ({r['wall_time_s']:.2f} s)")
        return job, r

    out: dict[str, dict] = {case: {} for case in cases}
    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        for (case, name, *_), r in pool.map(one, jobs):
            out[case][name] = r
    return {case: {name: out[case][name] for name, *_ in runs if name in out[case]}
            for case in cases}


# --------------------------------------------------------------------------------------------
# the figure

LABELS = {"backstepping_10kHz": "backstepping, 10 kHz", "backstepping_1kHz":
          "backstepping, 1 kHz", "fv_10kHz": "FV, 10 kHz", "fv_1kHz": "FV, 1 kHz",
          "fv_hardened_1kHz": "hardened FV, 1 kHz", "pd_1kHz": "PD + gravity, 1 kHz",
          "computed_torque_1kHz": "computed torque, 1 kHz"}
_STYLE = {"backstepping_10kHz": ("C0", "-"), "backstepping_1kHz": ("C0", "--"),
          "fv_10kHz": ("C3", "-"), "fv_1kHz": ("C3", "--"), "fv_hardened_1kHz": ("C2", "-"),
          "pd_1kHz": ("C7", ":"), "computed_torque_1kHz": ("C4", ":")}


#: Fixed margins (figure fractions) of the figure: room on the right for the legends. Fixed
#: rather than tight_layout and a tight bounding box, which draw the figure three times.
MARGINS = {"left": 0.075, "right": 0.72, "bottom": 0.075, "top": 0.95, "hspace": 0.2}


def figure(study: dict, duration: float):
    """Log-scale envelopes of max |e| (worse joint) per bin, every run, one panel per case."""
    from matplotlib.figure import Figure

    cases = list(study)
    fig = Figure(figsize=(10.8, 3.4 * len(cases)), dpi=150)
    fig.subplots_adjust(**MARGINS)
    axes = fig.subplots(len(cases), 1, sharex=True, squeeze=False)
    for ax, case in zip(axes[:, 0], cases):
        for name, r in study[case].items():
            env = r["envelope"]
            if not env["t"]:
                continue
            t = np.asarray(env["t"]) + env["bin"]
            y = np.max(np.asarray(env["max_abs_e"]), axis=1)
            colour, ls = _STYLE.get(name, (None, "-"))
            label = LABELS.get(name, name)
            if r["failed_time"] is not None:
                label += f" (diverged at {r['failed_time']:.1f} s)"
            ax.step(t, np.clip(y, 1e-7, None), where="pre", color=colour, linestyle=ls,
                    linewidth=1.1, label=label)
            if r["failed_time"] is not None:
                ax.plot([r["failed_time"]], [np.clip(y[-1], 1e-7, None)], "x", color=colour,
                        markersize=8)
        ax.set_yscale("log")
        ax.axvline(20.0, color="k", linewidth=0.6, linestyle="-.")
        ax.set_ylabel(f"max |e| per {study[case][next(iter(study[case]))]['envelope']['bin']:g}"
                      " s (rad)")
        ax.set_title({"paper": "paper's disturbance (decaying exosystem)",
                      "persistent": f"persistent disturbance (M_exo = [[0, {PERSISTENT_OMEGA:g}],"
                      f" [−{PERSISTENT_OMEGA:g}, 0]])"}.get(case, case), fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    axes[-1, 0].set_xlabel("time t (s); dash-dot line: the paper's 20 s horizon")
    axes[-1, 0].set_xlim(0.0, duration)
    return fig


def save_figure(study: dict, duration: float, folder, stem: str = "fig15_long_horizon",
                formats=("png",)) -> list:
    """Writes :func:`figure` as ``folder/stem.png`` (150 dpi) and other formats; returns paths."""
    from armctl import plots

    return plots.save(figure(study, duration), folder, stem, formats)
