"""Benchmark of ``armctl sweep``: 1,000 closed loops of 20 s at 1 kHz (docs/STUDIES.md).

250 random draws (known fraction 0.2-1.0, disturbance scale 0.5-2, omega(0) 0-2 per component,
q(0) +-0.5 rad about sec. 4.1) x the four controllers, each run 20 s at 1 kHz with 4 RK4
substeps, journaled to a temporary directory as a real sweep is (metrics, CSV, Parquet; no
plots). Timed with 1 worker and with N workers (threads, and processes), wall clock; the load
average is printed because the machine may be shared.

    PYTHONPATH=build/<dir>:python python scripts/bench_sweep.py [--workers 2] [--draws 250]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import tempfile
import time

from armctl import sweep as S


def study(draws: int) -> S.Study:
    return S.Study.from_dict(dict(
        controllers=list(S.DEFAULT_CONTROLLERS), mode="random", runs=draws, seed=1,
        duration=20.0, parameters={
            "known_fraction": {"low": 0.2, "high": 1.0},
            "disturbance_scale": {"low": 0.5, "high": 2.0},
            "omega0_1": {"low": 0.0, "high": 2.0}, "omega0_2": {"low": 0.0, "high": 2.0},
            "q0_1": {"low": -0.2, "high": 0.8}, "q0_2": {"low": 0.2, "high": 1.2}}))


def _cpu() -> float:
    """CPU seconds (user + system) of this process and its finished children."""
    a, b = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime


def timed(st, **kw) -> tuple[float, float, object]:
    with tempfile.TemporaryDirectory() as d:
        c0, t0 = _cpu(), time.perf_counter()
        res = S.run_sweep(st, d, progress=False, plots=False, **kw)
        return time.perf_counter() - t0, _cpu() - c0, res.table


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--draws", type=int, default=250)
    ap.add_argument("--skip-serial", action="store_true")
    ap.add_argument("--repeat", type=int, default=1,
                    help="interleave the configurations this many times; report min and median "
                    "(on a shared machine the minimum is the least disturbed figure)")
    a = ap.parse_args()
    st = study(a.draws)
    n = a.draws * len(st.controllers)
    out = {"runs": n, "cpus": os.cpu_count(), "python": platform.python_version(),
           "load_before": os.getloadavg()}
    tables = {}
    configs = [("threads", a.workers), ("processes", a.workers)]
    if not a.skip_serial:
        configs.insert(0, ("threads", 1))
    walls: dict = {}
    for _ in range(a.repeat):
        for backend, w in configs:
            wall, cpu, table = timed(st, backend=backend, workers=w)
            tables[(backend, w)] = table
            key = f"{backend}x{w}"
            walls.setdefault(key, []).append(wall)
            # cpu_share: CPU seconds we got per wall second (2.0 = both cores to ourselves)
            rec = {"wall_s": round(wall, 2), "runs_per_s": round(n / wall, 1),
                   "cpu_s": round(cpu, 1), "cpu_share": round(cpu / wall, 2),
                   "load": tuple(round(x, 1) for x in os.getloadavg())}
            print(key, rec, flush=True)
    for key, ws in walls.items():
        out[key] = {"wall_s": round(min(ws), 2), "wall_median_s": round(statistics.median(ws), 2),
                    "runs_per_s": round(n / min(ws), 1), "repeats": len(ws)}
    first = next(iter(tables.values()))
    out["identical_rows"] = all(t.equals(first) for t in tables.values())
    out["statuses"] = first["status"].value_counts().to_dict()
    if ("threads", 1) in tables:
        base = out["threadsx1"]["wall_s"]
        out["speedup_threads"] = round(base / out[f"threadsx{a.workers}"]["wall_s"], 2)
        out["speedup_processes"] = round(base / out[f"processesx{a.workers}"]["wall_s"], 2)
    out["load_after"] = os.getloadavg()
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
