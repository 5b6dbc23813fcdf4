"""Python-side benchmark of one control step , all on the same inputs, in one run.

    PYTHONPATH=build/<dir>:python python3 bench/bench_python.py [--quick] [--json PATH]
        [--closed-loop-substeps K [K ...] [--rounds R]]

For each controller (backstepping, FV) and node count N it times, per control step:

* ``cpp``        the C++ step in a C++ loop (``armctl_core.time_step``, GIL released);
* ``core_call``  ``armctl_core`` called once per step from Python (float64 arrays in, a new
  array out): what a Python control loop pays; ``core_call - cpp`` is the call overhead;
* ``numba``      the same step written as scalar code and jitted with Numba, in a jitted loop
  (kernel against kernel, the comparison with ``cpp``);
* ``numba_call`` the jitted one-step function called once per step from Python;
* ``reference``  the NumPy reference ``armctl.reference`` step (the specification in code);

and, per controller at N = 7, the whole 20 s closed loop inside ``armctl_core.simulate``
(per control period), and the same closed loop four ways in interleaved rounds
(``closed_loop_rows``: backstepping, FV and the hardened FV, at the default integrator and at
one substep): written in Numba (``_closed_loop``: the plant, the disturbance and exosystem, RK4
with the same substeps, logging q and tau; the paper's laws only), through ``armctl.simulate``,
through ``armctl_core.simulate`` (everything) and ``armctl_core.simulate(record=['q', 'tau'])``.
Every timing is a median over repeats; ratios are to ``cpp`` measured in the same run.
``--closed-loop-substeps 1 4`` runs only that closed-loop comparison, at 1 kHz with each
substep count (0: the default rule's count), timed in wall and in CPU seconds of the calling
thread (docs/INTEGRATOR.md quotes the CPU figures).
The inputs are ``armctl_core.bench_inputs`` (armctl/bench_inputs.hpp): the
reference trajectory plus small deterministic perturbations, cycled through a ring of
``armctl_core.BENCH_RING`` samples.

Before timing, the Numba kernels are checked against the NumPy reference (torques over a run
of steps agree to 1e-10 relative), so the Numba figure is of the same computation.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time

import armctl_core as core
import numpy as np
from armctl import reference as ref
from armctl._limits import resolve_substeps

try:
    import numba
except ImportError:  # pragma: no cover - numba is the `bench` extra
    numba = None

NODES = (7, 16, 32, 64, 128)
DT = 1e-3


# ---------------------------------------------------------------------------------------------
# Inputs
# ---------------------------------------------------------------------------------------------


def load_inputs(n: int) -> dict:
    """The benchmark inputs as float64 arrays, plus per-step Python objects for call paths."""
    d = core.bench_inputs(n, DT)
    d["n"] = n
    d["t_list"] = [float(x) for x in d["t"]]
    d["q_rows"] = [np.ascontiguousarray(r) for r in d["q"]]
    d["qd_rows"] = [np.ascontiguousarray(r) for r in d["qd"]]
    d["core_refs"] = [
        core.ReferenceSample(d["xd"][k], d["xd_dot"][k], d["xd_ddot"][k]) for k in range(n)
    ]
    d["ref_refs"] = [
        ref.ReferenceSample(d["xd"][k].copy(), d["xd_dot"][k].copy(), d["xd_ddot"][k].copy())
        for k in range(n)
    ]
    return d


# ---------------------------------------------------------------------------------------------
# Numba kernels: the reference step written as scalar code (DESIGN.md equations)
# ---------------------------------------------------------------------------------------------


def _nominal_vector(arm) -> np.ndarray:
    return np.array([arm.m1, arm.m2, arm.l1, arm.lc1, arm.lc2, arm.I1, arm.I2, arm.g])


if numba is not None:
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from numba_kernels import _closed_loop, _step_call, _step_loop  # noqa: E402


class NumbaCase:
    """The Numba kernel's constant arguments and fresh state for one (controller, N)."""

    def __init__(self, kind: str, n: int):
        self.kind = kind
        net = ref.RbfNetwork.default(8 if kind == "backstepping" else 4, n)
        self.centres = np.ascontiguousarray(net.centres)
        self.nib = -1.0 / (2.0 * net.widths**2)
        if kind == "backstepping":
            p = ref.BacksteppingParams(network=net)
            self.gains = np.array([p.r1, p.r2, p.kappa, p.sigma1, p.sigma2])
        else:
            p = ref.FVParams(network=net)
            self.gains = np.array([p.r1, p.beta, p.o0, p.o_rate])
        self.params = p
        self.arm = _nominal_vector(p.nominal)
        self.n = n
        self.reset()

    def reset(self):
        self.W = np.zeros((self.n, 2))
        self.theta = np.zeros(1)
        self.est = np.array([0.5, 0.5])  # a_hat, theta_hat (sec. 4.2)
        self.tau = np.empty(2)

    def loop(self, inp: dict, n_steps: int) -> float:
        return _step_loop(0 if self.kind == "backstepping" else 1, n_steps, inp["t"], inp["q"],
                          inp["qd"], inp["xd"], inp["xd_dot"], inp["xd_ddot"], self.gains,
                          self.arm, self.centres, self.nib, self.W, self.theta, self.est, DT,
                          self.tau)

    def call(self, inp: dict, k: int) -> np.ndarray:
        return _step_call(0 if self.kind == "backstepping" else 1, inp["t_list"][k],
                          inp["q_rows"][k], inp["qd_rows"][k], inp["xd"][k], inp["xd_dot"][k],
                          inp["xd_ddot"][k], self.gains, self.arm, self.centres, self.nib,
                          self.W, self.theta, self.est, DT)


class NumbaClosedLoop:
    """The paper's closed loop (sec. 4) for one law at N = 7, written in Numba (``_closed_loop``).

    Same plant, disturbance, exosystem, reference, RK4 substeps and paper gains as
    ``armctl.simulate(kind, dt=dt, substeps=substeps)``: ``substeps`` 0 (the default) takes the
    count from the rate by the same rule (``armctl._limits.substeps_for_rate``: the fewest RK4
    steps with dt/substeps <= 0.25 ms). Logs q and tau only. ``run(duration)`` returns (q, tau),
    each of shape (n + 1, 2), on fresh adaptive states.
    """

    def __init__(self, kind: str, n: int = 7, dt: float = DT, substeps: int = 0):
        self.case = NumbaCase(kind, n)
        substeps = resolve_substeps(dt, substeps)
        self.kind, self.dt, self.substeps = kind, dt, substeps
        arm, dist, rf = ref.ArmParams(), ref.DisturbanceParams(), ref.SinusoidReference()
        self.plant = _nominal_vector(arm)  # the true arm (the laws use case.arm, 0.6 of it)
        self.F = np.ascontiguousarray(dist.F, dtype=float)
        # the exosystem advanced exactly, as simulator.hpp does (e^{Mexo h/2}, e^{Mexo h})
        from armctl.reference.disturbance import exo_transition
        h = dt / substeps
        self.Eh = np.ascontiguousarray(exo_transition(dist, 0.5 * h))
        self.Ef = np.ascontiguousarray(exo_transition(dist, h))
        self.omega0 = np.array(dist.omega0, dtype=float)
        self.fd_amp = np.array(dist.fd_amplitude, dtype=float)
        self.fd_freq = float(dist.fd_frequency)
        self.ref_p = np.array([rf.amplitude, rf.frequency, rf.phase, rf.offset], dtype=float)
        self.x0 = np.array([0.3, 0.7, 0.0, 0.0])  # q(0), qd(0) (sec. 4.1)

    def run(self, duration: float = 20.0):
        n = int(round(duration / self.dt))
        q, tau = np.empty((n + 1, 2)), np.empty((n + 1, 2))
        c = self.case
        c.reset()
        _closed_loop(0 if self.kind == "backstepping" else 1, n, self.dt, self.substeps, self.x0,
                     self.plant, self.F, self.Eh, self.Ef, self.omega0, self.fd_amp, self.fd_freq,
                     self.ref_p, c.gains, c.arm, c.centres, c.nib, c.W, c.theta, c.est, q, tau)
        return q, tau


def agreement_horizon(q_a: np.ndarray, q_b: np.ndarray, tol: float) -> float:
    """The time (s) up to which two sampled trajectories agree to `tol` rad at every sample."""
    bad = np.flatnonzero(np.max(np.abs(q_a - q_b), axis=1) > tol)
    return (len(q_a) - 1 if bad.size == 0 else int(bad[0]) - 1) * DT


#: The closed loops of the report (bench/report_loop.py): (controller, hardened), each at the
#: default integrator (substeps 0: the rule's count, 4 at 1 kHz) and at one substep.
CLOSED_LOOP_CASES = (("backstepping", False), ("fv", False), ("fv", True))
CLOSED_LOOP_SUBSTEPS = (0, 1)


def closed_loop_core_controller(kind: str, hardened: bool = False):
    """A fresh compiled controller of the closed-loop comparison (N = 7, paper gains; the FV
    controller's ``FVParams.hardened(dt)`` preset when ``hardened``)."""
    if not hardened:
        return core_controller(kind, 7)
    params_cls = core.FVParams_[7]
    return core.FVController_[7](params_cls.hardened(DT, params_cls()))


def closed_loop_comparison(kind: str, duration: float, rounds: int, substeps: int = 0,
                           hardened: bool = False) -> dict:
    """The same closed loop four ways, timed in interleaved rounds (medians over the rounds):
    the Numba loop above, ``armctl.simulate`` (the front end), ``armctl_core.simulate`` (every
    signal) and ``armctl_core.simulate(record=["q", "tau"])`` (the signals the Numba loop logs);
    plus the agreement checks: the largest |q| and |tau| differences of the Numba loop to
    ``armctl.simulate``, and whether the core's q and tau (everything recorded, and q, tau
    only) equal the front end's bit for bit. Every one at 1 kHz with ``substeps`` RK4 steps a
    period (0: the rule's count, 4 at 1 kHz). The hardened FV preset (``hardened``) has no
    Numba loop (the Numba kernels write the paper's laws only): its Numba entries are None.
    Each is timed in wall ms (``*_ms``) and in CPU ms of this thread (``*_cpu_ms``:
    ``time.thread_time``; every loop runs on it), which a loaded machine moves less."""
    import armctl

    if hardened and kind != "fv":
        raise ValueError(f"hardened: only the FV controller has a hardened preset, not {kind!r}")
    loop = None if hardened or numba is None else NumbaClosedLoop(kind, substeps=substeps)
    resolved = resolve_substeps(DT, substeps)
    res = armctl.simulate(kind, duration=duration, substeps=substeps, hardened=hardened)
    settings = core.SimSettings(duration=duration, substeps=resolved)  # the rule's count
    everything = core.simulate(closed_loop_core_controller(kind, hardened), settings=settings)
    q_tau = core.simulate(closed_loop_core_controller(kind, hardened), settings=settings,
                          record=["q", "tau"])
    keys = ["simulate_ms", "core_ms", "core_q_tau_ms"]
    if loop is not None:
        loop.run(0.01)  # compilation
        q_nb, tau_nb = loop.run(duration)
        keys.insert(0, "numba_ms")
    samples: dict = {k: [] for k in keys}
    cpu: dict = {k.replace("_ms", "_cpu_ms"): [] for k in samples}

    def timed(key, fn, *args, **kw):
        t0, c0 = time.perf_counter_ns(), time.thread_time_ns()
        fn(*args, **kw)
        samples[key].append((time.perf_counter_ns() - t0) * 1e-6)
        cpu[key.replace("_ms", "_cpu_ms")].append((time.thread_time_ns() - c0) * 1e-6)

    for _ in range(rounds):
        if loop is not None:
            timed("numba_ms", loop.run, duration)
        timed("simulate_ms", armctl.simulate, kind, duration=duration, substeps=substeps,
              hardened=hardened)
        timed("core_ms", core.simulate, closed_loop_core_controller(kind, hardened),
              settings=settings)
        timed("core_q_tau_ms", core.simulate, closed_loop_core_controller(kind, hardened),
              settings=settings, record=["q", "tau"])
    samples.update(cpu)
    periods = int(round(duration / DT))
    row = {"controller": kind, "hardened": bool(hardened),
           "label": "fv (hardened)" if hardened else kind, "nodes": 7, "duration_s": duration,
           "periods": periods, "substeps": resolved, "default_substeps": substeps == 0,
           "rounds": rounds, "samples_ms": samples,
           "status": str(res.status),
           "max_abs_q_rad": float(np.max(np.abs(res.q))),
           "core_equals_simulate": bool(np.array_equal(everything["q"], res.q)
                                        and np.array_equal(everything["tau"], res.tau)),
           "core_q_tau_equals_simulate": bool(np.array_equal(q_tau["q"], res.q)
                                              and np.array_equal(q_tau["tau"], res.tau))}
    for key in ("numba_ms", "simulate_ms", "core_ms", "core_q_tau_ms"):
        for k in (key, key.replace("_ms", "_cpu_ms")):
            v = samples.get(k)
            row[k] = statistics.median(v) if v else None
            pp = k.replace("_ms", "_per_period_ns")
            row[pp] = row[k] * 1e6 / periods if v else None
    if loop is not None:
        row.update({
            "max_abs_diff_q_rad": float(np.max(np.abs(q_nb - res.q))),
            "max_abs_diff_tau": float(np.max(np.abs(tau_nb - res.tau))),
            "agree_1e12_until_s": agreement_horizon(q_nb, res.q, 1e-12),
            "ratio_numba_to_simulate": row["numba_ms"] / row["simulate_ms"],
            "cpu_ratio_numba_to_simulate": row["numba_cpu_ms"] / row["simulate_cpu_ms"],
            "ratio_numba_to_core": row["numba_ms"] / row["core_ms"],
            "ratio_numba_to_core_q_tau": row["numba_ms"] / row["core_q_tau_ms"]})
    else:
        row.update(dict.fromkeys(
            ("max_abs_diff_q_rad", "max_abs_diff_tau", "agree_1e12_until_s",
             "ratio_numba_to_simulate", "cpu_ratio_numba_to_simulate", "ratio_numba_to_core",
             "ratio_numba_to_core_q_tau")))
    return row


def closed_loop_rows(duration: float, rounds: int, cases=CLOSED_LOOP_CASES,
                     substeps=CLOSED_LOOP_SUBSTEPS) -> list[dict]:
    """closed_loop_comparison for every (controller, hardened) case at every substep count:
    the rows of BENCHMARKS.md's closed-loop section (bench/report_loop.py)."""
    rows = []
    for s in substeps:
        for kind, hardened in cases:
            r = closed_loop_comparison(kind, duration, rounds, s, hardened)
            rows.append(r)
            nb = r["numba_ms"]
            print(f"{r['label']:14s} substeps {r['substeps']}: numba "
                  f"{'–' if nb is None else f'{nb:.2f} ms'}, armctl.simulate "
                  f"{r['simulate_ms']:.2f} ms, core.simulate {r['core_ms']:.2f} ms, core q,tau "
                  f"{r['core_q_tau_ms']:.2f} ms", file=sys.stderr)
    return rows


def reference_controller(kind: str, n: int):
    net = ref.RbfNetwork.default(8 if kind == "backstepping" else 4, n)
    if kind == "backstepping":
        return ref.BacksteppingController(ref.BacksteppingParams(network=net))
    return ref.FVController(ref.FVParams(network=net))


def core_controller(kind: str, n: int):
    cls = core.BacksteppingController_[n] if kind == "backstepping" else core.FVController_[n]
    return cls()


def check_numba(inp: dict, kind: str, n: int, steps: int) -> float:
    """Max relative difference of the Numba torques to the NumPy reference over `steps` steps."""
    case = NumbaCase(kind, n)
    rc = reference_controller(kind, n)
    worst = 0.0
    for k in range(steps):
        a = case.call(inp, k)
        b = rc.step(inp["t_list"][k], inp["q_rows"][k], inp["qd_rows"][k], inp["ref_refs"][k], DT)
        worst = max(worst, float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b))))))
    return worst


# ---------------------------------------------------------------------------------------------
# The run
# ---------------------------------------------------------------------------------------------


def run(quick: bool) -> dict:
    K = core.BENCH_RING
    inp = load_inputs(K)
    nodes = (7, 64) if quick else NODES
    rounds = 3 if quick else 15
    cpp_steps = 20000 if quick else 50000  # per round
    call_steps = 2000 if quick else K
    numba_steps = 20000 if quick else 50000
    ref_steps = 50 if quick else 200

    out: dict = {
        "tool": "bench_python",
        "quick": quick,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": getattr(numba, "__version__", None),
        "armctl_core": getattr(core, "__version__", None),
        "armctl_core_file": os.path.abspath(core.__file__),
        "dt": DT,
        "ring": K,
        "steps": [],
        "loops": [],
        "numba_check": [],
        "closed_loops": [],
    }
    for kind in ("backstepping", "fv"):
        for n in nodes:
            row: dict = {"controller": kind, "nodes": n}
            cc = core_controller(kind, n)

            # armctl_core, one call per step from Python
            def core_calls(m, c=cc):
                step = c.step
                ts, qs, qds, rs = inp["t_list"], inp["q_rows"], inp["qd_rows"], inp["core_refs"]
                for i in range(m):
                    k = i % K
                    step(ts[k], qs[k], qds[k], rs[k], DT)

            # The Python loop's own cost (range, modulo, indexing), measured and subtracted.
            def empty_calls(m):
                ts, qs, qds, rs = inp["t_list"], inp["q_rows"], inp["qd_rows"], inp["core_refs"]
                for i in range(m):
                    k = i % K
                    (ts[k], qs[k], qds[k], rs[k], DT)

            rctl = reference_controller(kind, n)

            def ref_calls(m, rc=rctl):
                ts, qs, qds, rs = inp["t_list"], inp["q_rows"], inp["qd_rows"], inp["ref_refs"]
                for i in range(m):
                    k = i % K
                    rc.step(ts[k], qs[k], qds[k], rs[k], DT)

            # Interleaved rounds: every implementation is timed once per round, so all of them
            # see the same load of the shared machine; each figure is the median over rounds.
            impls = {
                "cpp_ns": lambda m: None,  # placeholder, timed by armctl_core.time_step below
                "core_call_ns": core_calls,
                "python_loop_ns": empty_calls,
                "reference_ns": ref_calls,
            }
            steps_of = {"core_call_ns": call_steps, "python_loop_ns": call_steps,
                        "reference_ns": ref_steps}
            if numba is not None:
                case, case2 = NumbaCase(kind, n), NumbaCase(kind, n)

                def numba_calls(m, c=case2):
                    for i in range(m):
                        c.call(inp, i % K)

                impls["numba_ns"] = lambda m, c=case: c.loop(inp, m)
                impls["numba_call_ns"] = numba_calls
                steps_of["numba_ns"] = numba_steps
                steps_of["numba_call_ns"] = call_steps
            samples: dict = {key: [] for key in impls}
            for key, fn in impls.items():  # warm-up (and Numba's compilation)
                if key != "cpp_ns":
                    fn(min(steps_of[key], 200))
            for _ in range(rounds):
                r = core.time_step(cc, n_steps=cpp_steps, repeats=1, dt=DT)
                samples["cpp_ns"].append(r["median_ns"])
                for key, fn in impls.items():
                    if key == "cpp_ns":
                        continue
                    m = steps_of[key]
                    fn(max(1, m // 5))  # re-warm caches and predictors after the other impls
                    t0 = time.perf_counter_ns()
                    fn(m)
                    samples[key].append((time.perf_counter_ns() - t0) / m)
            for key, v in samples.items():
                row[key] = statistics.median(v)
            row["cpp_samples_ns"] = samples["cpp_ns"]
            row["rounds"] = rounds
            row["call_overhead_ns"] = row["core_call_ns"] - row["python_loop_ns"] - row["cpp_ns"]
            cpp = row["cpp_ns"]
            row["ratio_reference_to_cpp"] = row["reference_ns"] / cpp
            if "numba_ns" in row:
                row["ratio_numba_to_cpp"] = row["numba_ns"] / cpp
                row["ratio_numba_call_to_cpp"] = row["numba_call_ns"] / cpp
            row["ratio_core_call_to_cpp"] = row["core_call_ns"] / cpp
            out["steps"].append(row)
            print(f"{kind:12s} N={n:3d}  cpp {cpp:8.1f} ns  core_call {row['core_call_ns']:8.1f}"
                  f"  numba {row.get('numba_ns', float('nan')):8.1f}"
                  f"  reference {row['reference_ns']:10.1f}", file=sys.stderr)

        if numba is not None:
            out["numba_check"].append(
                {"controller": kind, "nodes": 7,
                 "max_rel_diff": check_numba(inp, kind, 7, 50 if quick else 500)})

        # Whole closed loop inside armctl_core (N = 7), per control period.
        duration = 2.0 if quick else 20.0
        settings = core.SimSettings(duration=duration)
        periods = int(round(duration / DT))
        reps = 2 if quick else 7
        samples = []
        core.simulate(core_controller(kind, 7), settings=settings)  # warm-up
        status = None
        for _ in range(reps):
            c = core_controller(kind, 7)
            t0 = time.perf_counter_ns()
            res = core.simulate(c, settings=settings)
            samples.append(time.perf_counter_ns() - t0)
            status = res["status"]
        med = statistics.median(samples)
        out["loops"].append({
            "controller": kind, "nodes": 7, "duration_s": duration, "periods": periods,
            "substeps": resolve_substeps(DT, settings.substeps), "median_ms": med * 1e-6,
            "per_period_ns": med / periods,
            "samples_ms": [s * 1e-6 for s in samples], "status": status,
        })
    # The closed loop four ways (Numba, armctl.simulate, core.simulate everything and q, tau)
    # for every case at the default integrator and at one substep: the report's closed-loop
    # section (bench/report_loop.py), all from this one run.
    out["closed_loops"] = closed_loop_rows(2.0 if quick else 20.0, 3 if quick else 15)
    out["loadavg"] = list(os.getloadavg())
    return out


def substep_comparison(substeps=(1, 4), duration: float = 20.0, rounds: int = 7) -> dict:
    """Only the closed-loop comparison, for each case at each substep count (1 kHz):
    ``--closed-loop-substeps 1 4``."""
    rows = closed_loop_rows(duration, rounds, substeps=tuple(substeps))
    return {"closed_loops": rows, "loadavg": list(os.getloadavg())}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a few seconds, for CI")
    ap.add_argument("--json", help="write the results here (default: stdout)")
    ap.add_argument("--closed-loop-substeps", type=int, nargs="+", default=None, metavar="K",
                    help="only the closed loop (Numba, armctl.simulate, core) at 1 kHz with "
                         "each of these substep counts (0: the rule's count)")
    ap.add_argument("--rounds", type=int, default=7, help="rounds of --closed-loop-substeps")
    args = ap.parse_args(argv)
    if args.closed_loop_substeps:
        result = substep_comparison(args.closed_loop_substeps, 2.0 if args.quick else 20.0,
                                    args.rounds)
    else:
        result = run(args.quick)
    text = json.dumps(result, indent=2)
    if args.json:
        with open(args.json, "w") as f:
            f.write(text + "\n")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
