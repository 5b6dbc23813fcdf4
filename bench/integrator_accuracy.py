"""How accurate is the plant integration at each substep count, and what does it cost?

The closed loop of sec. 4 holds τ over a control period and advances the plant by `substeps`
classical RK4 steps. This script runs every controller of the paper study (backstepping, FV as
designed, FV hardened, PD, computed torque; the 20 s scenario of ``armctl.simulate``, N = 7,
paper gains) on the compiled core at 1 kHz and 10 kHz with substeps 1, 2, 4 and 8, and compares
q and τ against a fine solution of the same sampled loop: the same rate with the plant
integrated by 32 substeps (1 kHz, h = 31.25 µs) or 16 (10 kHz, h = 6.25 µs). The controller
samples the same instants in every run, only the plant integration differs, so the difference
is the integration error (and, in a loop that amplifies differences, what that error grows
into: hence the first second beside the whole run). The cost is the CPU seconds of the calling
thread (``time.thread_time``: the loop runs on it with the GIL released) per control period,
the median of interleaved repeats, recording only q and τ.

    python bench/integrator_accuracy.py [--repeats 3] [--json PATH] [--markdown PATH]
        [--duration 20]

``--markdown`` writes the table of docs/INTEGRATOR.md.
"""

from __future__ import annotations

import argparse
import json
import time

import armctl_core as core
import numpy as np
from armctl import longrun

SUBSTEPS = (1, 2, 4, 8)
#: Substeps of the fine solution at each control period (s).
FINE_SUBSTEPS = {1e-3: 32, 1e-4: 16}
#: The paper study's controllers: label -> (controller, hardened).
CONTROLLERS = {
    "backstepping": ("backstepping", False),
    "FV as designed": ("fv", False),
    "FV hardened": ("fv", True),
    "PD": ("pd", False),
    "computed torque": ("computed_torque", False),
}
#: Samples of q and τ compared (every sample) and the head of the run reported apart (s).
FIRST = 1.0


def _setup(controller: str, dt: float, duration: float, hardened: bool):
    ctrl, arm, dist, ref, settings, _ = longrun._core_setup(controller, dt, duration, hardened,
                                                              None)
    return ctrl, arm, dist, ref, settings


def run(objs, substeps: int) -> tuple[np.ndarray, np.ndarray, float]:
    """One run of ``objs`` (see :func:`_setup`) at ``substeps``: (q, τ, CPU s)."""
    ctrl, arm, dist, ref, s = objs
    settings = core.SimSettings(dt=s.dt, substeps=substeps, duration=s.duration, q0=s.q0,
                                qd0=s.qd0)
    ctrl.reset()
    t0 = time.thread_time()
    out = core.simulate(ctrl, arm, dist, ref, settings, record=["q", "tau"])
    cpu = time.thread_time() - t0
    if out["status"] != "ok":
        raise RuntimeError(f"dt={s.dt} substeps={substeps}: {out['status']}")
    return np.asarray(out["q"]), np.asarray(out["tau"]), cpu


def measure(repeats: int = 3, duration: float = 20.0, rates=(1e-3, 1e-4)) -> list[dict]:
    """Every row of the table (see the module's docstring)."""
    rows = []
    for label, (controller, hardened) in CONTROLLERS.items():
        for dt in rates:
            objs = _setup(controller, dt, duration, hardened)
            fine_sub = FINE_SUBSTEPS[dt]
            q_f, tau_f, _ = run(objs, fine_sub)
            n = q_f.shape[0] - 1
            head = int(round(FIRST / dt)) + 1  # samples of the first second
            cpu: dict[int, list[float]] = {s: [] for s in SUBSTEPS}
            errs = {}
            for _ in range(repeats):  # interleaved: every substep count in every round
                for s in SUBSTEPS:
                    q, tau, c = run(objs, s)
                    cpu[s].append(c)
                    dq, dtau = np.abs(q - q_f), np.abs(tau - tau_f)
                    errs[s] = (float(dq.max()), float(dq[:head].max()), float(dtau.max()),
                               float(dtau[:head].max()))
            for s in SUBSTEPS:
                med = float(np.median(cpu[s]))
                rows.append({"controller": label, "rate_hz": round(1.0 / dt), "substeps": s,
                             "step_us": dt / s * 1e6, "fine_substeps": fine_sub,
                             "max_dq_rad": errs[s][0], "max_dq_first_s_rad": errs[s][1],
                             "max_dtau_nm": errs[s][2], "max_dtau_first_s_nm": errs[s][3],
                             "cpu_s": med, "cpu_ns_per_period": med * 1e9 / n,
                             "duration_s": duration})
    return rows


def markdown(rows: list[dict]) -> str:
    """The table of docs/INTEGRATOR.md."""
    lines = ["| controller | rate | substeps | h (µs) | max abs Δq, whole run (rad) "
             "| max abs Δq, first 1 s (rad) | max abs Δτ, whole run (N m) "
             "| max abs Δτ, first 1 s (N m) | CPU ns / period |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['controller']} | {r['rate_hz'] // 1000} kHz | {r['substeps']} | "
                     f"{r['step_us']:g} | {r['max_dq_rad']:.1e} | {r['max_dq_first_s_rad']:.1e} "
                     f"| {r['max_dtau_nm']:.1e} | {r['max_dtau_first_s_nm']:.1e} "
                     f"| {r['cpu_ns_per_period']:.0f} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--duration", type=float, default=20.0, help="simulated time (s)")
    ap.add_argument("--json", default=None, help="write the rows as JSON here")
    ap.add_argument("--markdown", default=None, help="write the Markdown table here")
    args = ap.parse_args(argv)
    rows = measure(args.repeats, args.duration)
    table = markdown(rows)
    print(table, end="")
    if args.markdown:
        with open(args.markdown, "w") as fh:
            fh.write(table)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rows": rows}, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
