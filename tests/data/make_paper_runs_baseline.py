"""Regenerates paper_runs_baseline.npz beside this file: every 100th sample of t, q and tau of the
paper's four runs (backstepping and FV at 1 kHz and 10 kHz, 20 s, the paper's settings) and of
the hardened FV at 1 kHz, from the installed core.

Run it only when a change is meant to alter the numbers, and state in the commit message the
largest difference from the old arrays (printed here)."""

from pathlib import Path

import armctl
import numpy as np

RUNS = [("backstepping", 1e-3, False), ("backstepping", 1e-4, False), ("fv", 1e-3, False),
        ("fv", 1e-4, False), ("fv", 1e-3, True)]
PATH = Path(__file__).with_name("paper_runs_baseline.npz")


def tag(controller: str, dt: float, hardened: bool) -> str:
    return f"{controller}{'_hardened' if hardened else ''}_{int(round(1 / dt))}"


def compute() -> dict:
    out = {}
    for controller, dt, hardened in RUNS:
        r = armctl.simulate(controller, dt=dt, duration=20.0, hardened=hardened)
        name = tag(controller, dt, hardened)
        out[f"{name}_t"] = np.asarray(r.t)[::100]
        out[f"{name}_q"] = np.asarray(r.q)[::100]
        out[f"{name}_tau"] = np.asarray(r.tau)[::100]
    return out


if __name__ == "__main__":
    new = compute()
    if PATH.exists():
        old = np.load(PATH)
        for k in sorted(new):
            if k in old.files and old[k].shape == new[k].shape:
                print(f"{k}: max |new - old| = {np.max(np.abs(new[k] - old[k])):.3g}")
            else:
                print(f"{k}: new")
    np.savez(PATH, **new)
    print(f"wrote {PATH.name}")
