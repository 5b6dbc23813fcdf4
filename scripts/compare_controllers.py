"""The comparison table of docs/STUDIES.md: the four controllers on the paper's scenario (sec. 4)
at 1 kHz and 10 kHz, with the reproduction's metrics (armctl.metrics via armctl.sweep.run_one).

    PYTHONPATH=build/<dir>:python python scripts/compare_controllers.py
"""

from __future__ import annotations

from armctl import sweep as S


def main() -> None:
    st = S.Study.from_dict(dict(controllers=list(S.DEFAULT_CONTROLLERS), mode="grid",
                                parameters={"rate_hz": [1000.0, 10000.0]}))
    t = S.run_sweep(st, None, workers=2, progress=False).table
    print("| controller | rate | status | max abs(e) t≥10 s, j1, j2 (rad) | RMS e t≥10 s, j1, j2 "
          "(rad) | max abs(τ), j1, j2 (N·m) | max abs(τ) t≥10 s (N·m) | τ TV, j1, j2 (N·m/s) |")
    print("|---|---|---|---|---|---|---|---|")
    for _, r in t.sort_values(["rate_hz", "run_id"]).iterrows():
        print(f"| {r.controller} | {r.rate_hz / 1000:g} kHz | {r.status} | "
              f"{r.max_abs_e1:.3g}, {r.max_abs_e2:.3g} | {r.rms_e1:.3g}, {r.rms_e2:.3g} | "
              f"{r.max_abs_tau1:.3g}, {r.max_abs_tau2:.3g} | "
              f"{r.max_abs_tau_steady1:.3g}, {r.max_abs_tau_steady2:.3g} | "
              f"{r.tau_tv1:.3g}, {r.tau_tv2:.3g} |")


if __name__ == "__main__":
    main()
