"""How accurate is the plant integration at each substep count, and what does it cost?

The closed loop of sec. 4 holds τ over a control period and advances the plant by `substeps`
classical RK4 steps. This script runs the paper's 20 s scenario (N = 7, paper gains) through
`armctl_core.simulate` at 1 kHz and 10 kHz with substeps 1, 2, 4 (the default) and 8, and
compares q against a reference solution of the same sampled loop whose plant is integrated
much more finely (1 kHz: 64 substeps, h = 15.6 µs; 10 kHz: 16 substeps, h = 6.25 µs). The
controller samples the same instants in every run, so the difference is the integration error
alone (and, for loops that amplify differences, what that error grows into). Times are medians
of interleaved repeats, recording only q and τ.

    python bench/integrator_accuracy.py [--repeats 5] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import time

import armctl_core as core
import numpy as np

SUBSTEPS = (1, 2, 4, 8)
REFERENCE_SUBSTEPS = {1e-3: 64, 1e-4: 16}
CONTROLLERS = {"backstepping": core.BacksteppingController_N7, "fv": core.FVController_N7}


def run(make, dt: float, substeps: int) -> tuple[np.ndarray, float]:
    settings = core.SimSettings(dt=dt, duration=20.0, substeps=substeps)
    t0 = time.perf_counter()
    out = core.simulate(make(), settings=settings, record=["q", "tau"])
    wall = time.perf_counter() - t0
    if out["status"] != "ok":
        raise RuntimeError(f"dt={dt} substeps={substeps}: {out['status']}")
    return out["q"], wall


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", default=None, help="write the table as JSON here")
    args = ap.parse_args(argv)
    rows = []
    for name, make in CONTROLLERS.items():
        for dt, ref_sub in REFERENCE_SUBSTEPS.items():
            q_ref, _ = run(make, dt, ref_sub)
            n = q_ref.shape[0] - 1
            first = int(round(1.0 / dt)) + 1  # samples of the first second
            walls: dict[int, list[float]] = {s: [] for s in SUBSTEPS}
            errs = {}
            for _ in range(args.repeats):  # interleaved: every substep count in every round
                for s in SUBSTEPS:
                    q, wall = run(make, dt, s)
                    walls[s].append(wall)
                    errs[s] = (float(np.max(np.abs(q - q_ref))),
                               float(np.max(np.abs(q[:first] - q_ref[:first]))))
            for s in SUBSTEPS:
                med = float(np.median(walls[s]))
                rows.append({"controller": name, "rate_hz": round(1.0 / dt), "substeps": s,
                             "reference_substeps": ref_sub, "max_err_rad": errs[s][0],
                             "max_err_first_s_rad": errs[s][1], "median_ms": med * 1e3,
                             "per_period_ns": med * 1e9 / n})
    print("| controller | rate | substeps | max abs q − q_ref, 20 s (rad) | first 1 s (rad) "
          "| run (ms) | per period (ns) |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['controller']} | {r['rate_hz']} Hz | {r['substeps']} | "
              f"{r['max_err_rad']:.1e} | {r['max_err_first_s_rad']:.1e} | "
              f"{r['median_ms']:.2f} | {r['per_period_ns']:.0f} |")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rows": rows}, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
