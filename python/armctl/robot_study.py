"""The Panda study of docs/ROBOTS.md: every controller on the Panda (7 joints) at 1 kHz.

The matrix: 5 controllers (backstepping, FV as designed, FV hardened, PD + gravity, computed
torque) x 2 plants (armctl's own simulator with the Pinocchio model, MuJoCo) x 2 cases (the
nominal model knows 60 % of every inertial; the same plus an unknown 2 kg payload on the hand).
Torques are limited to the Panda's URDF effort limits (87 N m joints 1-4, 12 N m joints 5-7)
by the safety layer (``SafetyParams7.tau_max``); every joint has an armature of 0.1 kg m^2 in
the plant and in the nominal model (scaled by 0.6 like every inertial); the paper's disturbance
f = F omega + f_d(t) (sec. 4) is applied with joint i taking the pattern of joint i mod 2.

Run: ``python -m armctl.robot_study --out DIR`` (one line per run; writes DIR/robots_study.json,
DIR/robots_tables.md and the figures DIR/robots_*.png; ``--docs`` also refreshes docs/ROBOTS.md,
docs/figures and BENCHMARKS.md's Remark 2 section). The tables in the documents are generated
from the JSON by :func:`tables` and :func:`remark2_table` (tests/robots/test_robot_study.py
checks they are not stale).
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import time
from pathlib import Path

import numpy as np

CONTROLLERS = ("backstepping", "fv", "fv_hardened", "pd", "computed_torque")
LABELS = {"backstepping": "backstepping", "fv": "FV as designed", "fv_hardened": "FV hardened",
          "pd": "PD + gravity", "computed_torque": "computed torque"}
PLANTS = ("armctl", "mujoco")
#: case -> payload mass (kg) on the hand, unknown to the controller
CASES = {"nominal": 0.0, "payload": 2.0}
DT = 1e-3               #: control period (s): 1 kHz
SUBSTEPS = 2            #: plant integration steps per period (RK4, both plants)
DURATION = 10.0         #: simulated time per run (s)
TAIL = 5.0              #: the metrics are taken over the last TAIL seconds
KNOWN_FRACTION = 0.6    #: the nominal model: every inertial of the URDF times 0.6
#: MuJoCo only: joint damping (N m s/rad) and Coulomb friction loss (N m) the controllers do
#: not know (armctl's plant has neither)
MUJOCO_DAMPING = 0.1
MUJOCO_FRICTIONLOSS = 0.2
_SAT_EPS = 1e-9         #: |tau_i| >= (1 - eps) tau_max_i counts as saturated

MARK_BEGIN = "<!-- begin generated: robot_study tables -->"
MARK_END = "<!-- end generated: robot_study tables -->"
BENCH_BEGIN = "<!-- begin generated: robot_study remark 2 -->"
BENCH_END = "<!-- end generated: robot_study remark 2 -->"
#: the checkout whose documents --docs refreshes: this module's, when run from a checkout
#: (python/armctl/), else the current directory (an installed package)
_HERE = Path(__file__).resolve().parents[2]
ROOT = _HERE if (_HERE / "docs" / "ROBOTS.md").is_file() else Path.cwd()
STORED_JSON = ROOT / "docs" / "figures" / "robots_study.json"


# -------------------------------------------------------------------------------------------
# set-up
# -------------------------------------------------------------------------------------------


def reference(robot):
    """The desired trajectory, armctl.simulate(robot=...)'s default (armctl.robot_sim): the
    sinusoid x_d,i = q_mid,i + A_i sin(t + phase_i), phase pi/2 on odd joints, A_i = min(0.2 rad,
    a quarter of joint i's half range) (0.2 rad on every Panda joint)."""
    from armctl.robot_sim import trajectory_of

    return trajectory_of(None, robot, DURATION, robot.n)[0]


def check_trajectory(robot) -> float:
    """The smallest distance (rad) of the trajectory to a joint limit (> 0: within them)."""
    ref = reference(robot)
    amp = np.abs(np.asarray(ref.amplitude)) + np.abs(np.asarray(ref.offset) - robot.q_mid)
    lo, hi = robot.lower_position_limit, robot.upper_position_limit
    return float(min(np.min(robot.q_mid - amp - lo), np.min(hi - robot.q_mid - amp)))


def _base(name: str) -> tuple[str, bool]:
    """(registry controller, hardened) of a study controller name (``fv_hardened``: FV's
    hardened preset); ValueError for a name the study does not run."""
    base, hardened = ("fv", True) if name == "fv_hardened" else (name, False)
    if base not in ("backstepping", "fv", "pd", "computed_torque"):
        raise ValueError(f"controller: expected one of {', '.join(CONTROLLERS)}, got {name!r}")
    return base, hardened


def _objects(name: str, plant: str, payload: float, duration: float, robot, n_nodes: int = 7):
    from armctl.robot_sim import robot_objects

    base, hardened = _base(name)
    return robot_objects(base, robot=robot, plant=plant, payload=payload, hardened=hardened,
                         known_fraction=KNOWN_FRACTION, dt=DT, substeps=SUBSTEPS,
                         duration=duration, n_nodes=n_nodes)


def make_controller(name: str, robot=None, network=None, n_nodes: int = 7):
    """The compiled 7-joint controller ``name`` of the study (armctl.robot_sim.robot_objects:
    60 % nominal model, the Panda's torque limits) with ``n_nodes`` RBF nodes (FV,
    backstepping), its network replaced by ``network`` (of that node count) when given."""
    from armctl.robots import load_robot

    o = _objects(name, "armctl", 0.0, DURATION, robot or load_robot("panda"), n_nodes)
    if network is None:
        return o["controller"]
    params = o["params"]
    params.network = network
    return type(o["controller"])(params)


def run_one(name: str, plant: str, payload: float, duration: float = DURATION, robot=None,
            network=None, n_nodes: int = 7) -> dict:
    """One closed-loop run through armctl's robot front end (``armctl.simulate(robot=...)``'s
    objects: nominal model, payload in the plant only, torque limits, disturbance): arrays t
    (K,), q, xd, tau, f (K, 7), the controller's internals, status; on armctl's plant also mu
    (lumped uncertainty). The MuJoCo runs are ``armctl.simulate(..., plant="mujoco",
    damping=MUJOCO_DAMPING, frictionloss=MUJOCO_FRICTIONLOSS)`` (its C++ loop); ``network``
    (a replaced RBF network) applies to armctl's plant only."""
    import armctl_core as core

    from armctl.robots import load_robot

    robot = robot or load_robot("panda")
    o = _objects(name, plant, payload, duration, robot, n_nodes)
    ctrl = o["controller"]
    if network is not None:
        ctrl = make_controller(name, robot, network, n_nodes)
    start = time.perf_counter()
    if plant == "armctl":
        settings = core.SimSettings7(dt=DT, substeps=SUBSTEPS, duration=duration, q0=o["q0"],
                                     qd0=o["qd0"])
        out = core.simulate(ctrl, o["plant_model"], o["disturbance"], o["reference"], settings)
        run = {k: np.asarray(v) for k, v in out.items() if isinstance(v, np.ndarray)}
        run["status"] = str(out["status"])
    elif plant == "mujoco":
        import armctl

        if network is not None:
            raise ValueError("network: a replaced network applies to plant='armctl' runs only")
        base, hardened = _base(name)
        res = armctl.simulate(base, robot=robot, plant="mujoco", payload=payload,
                              hardened=hardened, known_fraction=KNOWN_FRACTION, dt=DT,
                              substeps=SUBSTEPS, duration=duration, damping=MUJOCO_DAMPING,
                              frictionloss=MUJOCO_FRICTIONLOSS)
        run = {k: np.asarray(getattr(res, k)) for k in ("t", "q", "qd", "xd", "tau", "f")}
        run.update({k: np.asarray(v) for k, v in res.internals.items()})
        run["status"] = res.status
        run["loop"] = res.config["loop"]
    else:
        raise ValueError(f"plant: expected one of {', '.join(PLANTS)}, got {plant!r}")
    run["wall_s"] = time.perf_counter() - start
    run["tau_max"] = np.asarray(robot.torque_limit, dtype=float)
    run["nominal"], run["params"] = o["nominal_model"], ctrl.params
    return run


# -------------------------------------------------------------------------------------------
# metrics
# -------------------------------------------------------------------------------------------


def metrics(run: dict, tail: float = TAIL) -> dict:
    """Per joint over t >= t_end - tail: max |e| and RMS of e = q - x_d (rad); over the whole
    run: max |tau| / tau_max and the share of periods with |tau_i| at its limit; the share of
    periods with any joint saturated. A run that stopped early gets status != "ok" and its
    metrics over the rows it kept."""
    t, e, tau = run["t"], run["q"] - run["xd"], run["tau"]
    lim = run["tau_max"]
    tail_rows = t >= t[-1] - tail + 0.5 * DT
    et = e[tail_rows]
    sat = np.abs(tau) >= (1.0 - _SAT_EPS) * lim
    return {
        "status": run["status"], "t_end": float(t[-1]),
        "max_e": np.max(np.abs(et), axis=0).tolist(),
        "rms_e": np.sqrt(np.mean(et ** 2, axis=0)).tolist(),
        "max_tau_ratio": (np.max(np.abs(tau), axis=0) / lim).tolist(),
        "sat_share": np.mean(sat, axis=0).tolist(),
        "sat_any": float(np.mean(np.any(sat, axis=1))),
    }


def network_terms(name: str, run: dict, tail: float = TAIL) -> dict | None:
    """What the RBF network contributes, on armctl's plant (where mu, the lumped uncertainty,
    is known), over the tail: backstepping's ||W_hat^T S|| (eq. 9) against ||mu||; FV's robust
    network term ||s|| (a phi)^2 / sqrt(||s||^2 (a phi)^2 + o^2) of (19) and its bound a phi
    against ||mu||, with ||S|| = phi - 1, the network's own part of phi."""
    if "mu" not in run:
        return None
    rows = run["t"] >= run["t"][-1] - tail + 0.5 * DT
    mu = np.linalg.norm(run["mu"][rows], axis=1)
    out = {"mu_rms": float(np.sqrt(np.mean(mu ** 2))), "mu_max": float(np.max(mu))}
    if name == "backstepping":
        ws = np.linalg.norm(run["nn_output"][rows], axis=1)
        out.update(net_rms=float(np.sqrt(np.mean(ws ** 2))), net_max=float(np.max(ws)),
                   W_norm_end=float(run["W_norm"][-1]))
    elif name.startswith("fv"):
        s = np.linalg.norm(run["s"][rows], axis=1)
        aphi, o = run["a_phi"][rows].ravel(), run["o"][rows].ravel()
        term = s * aphi ** 2 / np.sqrt(s ** 2 * aphi ** 2 + o ** 2)
        S = run["phi"][rows].ravel() - 1.0
        out.update(net_rms=float(np.sqrt(np.mean(term ** 2))), net_max=float(np.max(term)),
                   a_phi_mean=float(np.mean(aphi)), S_min=float(np.min(S)),
                   S_max=float(np.max(S)))
    else:
        return None
    return out


def fv_requested(run: dict) -> dict | None:
    """What the FV law (19) asked for before the safety layer clipped it, recomputed from an
    FV run on armctl's plant (internals s, a_phi, o; theta_hat of the previous period, the
    estimate the torque used; the nominal M, C, G at the recorded q, q_dot):
    tau = -r1 s + C q_dot + G - C s - M L - 2 s th^2 / sqrt(|s|^2 th^2 + o^2)
          - s (a phi)^2 / sqrt(|s|^2 (a phi)^2 + o^2),  L = beta e_dot - xd_ddot.
    Returns the largest |tau_i| asked for per joint, and the largest mismatch with the applied
    torque over the periods nothing saturated (the recomputation's own check)."""
    if "a_phi" not in run or "xd_ddot" not in run:
        return None
    p, nom = run["params"], run["nominal"]
    r1, beta = float(np.max(p.r1)), float(np.max(p.beta))
    th = np.concatenate([[float(p.theta_hat0)], run["theta_hat"].ravel()[:-1]])
    asked = np.zeros_like(run["tau"])
    for k in range(len(run["t"])):
        q, qd, s = run["q"][k], run["qd"][k], run["s"][k]
        L = beta * (qd - run["xd_dot"][k]) - run["xd_ddot"][k]
        C = np.asarray(nom.coriolis(q, qd))
        ns, ap, o = np.linalg.norm(s), float(run["a_phi"][k]), float(run["o"][k])
        asked[k] = (-r1 * s + C @ qd + np.asarray(nom.gravity(q)) - C @ s
                    - np.asarray(nom.inertia(q)) @ L
                    - 2 * s * th[k] ** 2 / np.sqrt(ns ** 2 * th[k] ** 2 + o ** 2)
                    - s * ap ** 2 / np.sqrt(ns ** 2 * ap ** 2 + o ** 2))
    free = ~np.any(np.abs(run["tau"]) >= (1.0 - _SAT_EPS) * run["tau_max"], axis=1)
    return {"asked_max": np.max(np.abs(asked), axis=0).tolist(),
            "check": float(np.max(np.abs(asked[free] - run["tau"][free])))}


def spread_centres(robot, n_inputs: int, n_nodes: int) -> np.ndarray:
    """RBF centres (n_inputs, n_nodes) spread over the trajectory's range instead of the
    default [-1.5, 1.5] diagonal: node j at q = q_mid + A (2j/(N-1) - 1) in the position
    inputs and velocity-like inputs (the rest) at A w (2j/(N-1) - 1), A, w the reference's
    amplitudes and frequencies."""
    ref = reference(robot)
    n = robot.n
    amp, w = np.asarray(ref.amplitude), np.asarray(ref.frequency)
    c = np.empty((n_inputs, n_nodes))
    for j in range(n_nodes):
        u = 2.0 * j / (n_nodes - 1) - 1.0
        c[:n, j] = np.asarray(ref.offset) + amp * u
        c[n:, j] = np.tile(amp * w * u, n_inputs // n - 1)
    return c


def centre_check(duration: float = DURATION, log=print) -> list[dict]:
    """Backstepping and FV on armctl's plant, nominal case, for every node count the core binds
    for 7 joints (``armctl_core.ARM_NODE_COUNTS``: 7 and 28), with the default centres and with
    :func:`spread_centres` (same widths)."""
    import armctl_core as core

    from armctl.robots import load_robot

    robot = load_robot("panda")
    rows = []
    for name, n_in in (("backstepping", 4 * robot.n), ("fv", 2 * robot.n)):
        for nodes in core.ARM_NODE_COUNTS:
            network_cls = core.RbfNetwork_[(nodes, n_in)]
            for placement in ("default", "spread"):
                net = None
                if placement == "spread":
                    base = make_controller(name, robot, n_nodes=nodes).params.network
                    net = network_cls(spread_centres(robot, n_in, nodes), np.asarray(base.widths))
                run = run_one(name, "armctl", 0.0, duration, robot, net, nodes)
                m, nt = metrics(run), network_terms(name, run)
                rows.append({"controller": name, "inputs": n_in, "nodes": nodes,
                             "centres": placement, "max_e": max(m["max_e"]),
                             "status": m["status"], **nt})
                log(f"centres {name:13s} N={nodes:<3d} {placement:8s} max|e| "
                    f"{max(m['max_e']):.3e} rad  net rms {nt['net_rms']:.3g}  "
                    f"|mu| rms {nt['mu_rms']:.3g}")
    return rows


# -------------------------------------------------------------------------------------------
# Remark 2: adaptive parameters and step times at n = 7
# -------------------------------------------------------------------------------------------


def remark2_timing(rounds: int = 21, steps: int = 2000, log=print) -> dict:
    """FV and backstepping steps on the Panda (N = 7, 60 % nominal model), timed from Python
    in interleaved rounds (FV, backstepping, backstepping, FV, ...) on the states of an FV run:
    median ns per call of ``try_step`` (binding overhead included, the same for both)."""
    import armctl_core as core

    from armctl.robots import load_robot

    robot = load_robot("panda")
    run = run_one("fv", "armctl", 0.0, steps * DT, robot)
    ref = reference(robot)
    samples = [(float(t), np.ascontiguousarray(q), np.ascontiguousarray(qd), ref.sample(float(t)))
               for t, q, qd in zip(run["t"], run["q"], run["qd"])]
    ctrls = {name: make_controller(name, robot) for name in ("fv", "backstepping")}
    times = {name: [] for name in ctrls}
    for r in range(rounds):
        order = ("fv", "backstepping") if r % 2 == 0 else ("backstepping", "fv")
        for name in order:
            c = ctrls[name]
            c.reset()
            step = c.try_step
            t0 = time.perf_counter_ns()
            for t, q, qd, s in samples:
                step(t, q, qd, s, DT)
            times[name].append((time.perf_counter_ns() - t0) / len(samples))
    nodes = core.FVParams7.n_nodes
    out = {"rounds": rounds, "steps": len(samples), "nodes": nodes,
           "params_fv": 2, "params_bs": nodes * robot.n + 1,
           "fv_ns": float(np.median(times["fv"])),
           "bs_ns": float(np.median(times["backstepping"]))}
    out["ratio"] = out["bs_ns"] / out["fv_ns"]
    log(f"remark 2: FV {out['fv_ns']:.0f} ns, backstepping {out['bs_ns']:.0f} ns per step "
        f"({rounds} interleaved rounds of {len(samples)} steps)")
    return out


# -------------------------------------------------------------------------------------------
# the matrix, tables, documents
# -------------------------------------------------------------------------------------------


def run_study(duration: float = DURATION, controllers=CONTROLLERS, plants=PLANTS, cases=CASES,
              log=print, keep_runs: bool = False):
    """Every (controller, plant, case); returns (results, runs): results JSON-ready, runs the
    arrays by key "controller/plant/case" (only with ``keep_runs``)."""
    from armctl.robots import load_robot

    robot = load_robot("panda")
    results = {"config": {"robot": "panda", "dt": DT, "substeps": SUBSTEPS, "duration": duration,
                          "tail": TAIL, "known_fraction": KNOWN_FRACTION,
                          "amplitude": np.asarray(reference(robot).amplitude).tolist(),
                          "armature": robot.armature.tolist(),
                          "tau_max": robot.torque_limit.tolist(),
                          "payload": {k: v for k, v in cases.items()},
                          "mujoco_damping": MUJOCO_DAMPING,
                          "mujoco_frictionloss": MUJOCO_FRICTIONLOSS,
                          "limit_margin": check_trajectory(robot)},
               "runs": []}
    runs = {}
    for case in cases:
        for plant in plants:
            for name in controllers:
                run = run_one(name, plant, cases[case], duration, robot)
                row = {"controller": name, "plant": plant, "case": case,
                       "wall_s": run["wall_s"], **metrics(run)}
                nt = network_terms(name, run)
                if nt:
                    row["network"] = nt
                if name == "fv" and plant == "armctl":
                    row["asked"] = fv_requested(run)
                results["runs"].append(row)
                log(f"{name:15s} {plant:6s} {case:8s} {row['status']:10s} "
                    f"max|e| {max(row['max_e']):.3e} rad  max|tau|/lim "
                    f"{max(row['max_tau_ratio']):.2f}  sat {100 * row['sat_any']:.1f} %  "
                    f"({run['wall_s']:.1f} s)")
                if keep_runs:
                    runs[f"{name}/{plant}/{case}"] = run
    return results, runs


def _e(x: float) -> str:
    return f"{x:.2e}" if x < 1e-2 or x >= 100 else f"{x:.3f}"


def tables(results: dict) -> str:
    """The markdown tables of the study (from the JSON of :func:`run_study`)."""
    cfg = results["config"]
    L = [f"Generated by `python -m armctl.robot_study --docs` from "
         f"`docs/figures/robots_study.json`: {cfg['duration']:g} s at "
         f"{1 / cfg['dt']:g} Hz, errors over the last {cfg['tail']:g} s, torques over the "
         f"whole run.", "",
         "| controller | plant | case | status | max \\|e\\| (rad), joints 1–7 | worst RMS e (rad) "
         "| max \\|τ\\|/limit, joints 1–7 | periods saturated |",
         "|---|---|---|---|---|---|---|---|"]
    for r in results["runs"]:
        st = r["status"] if r["status"] == "ok" else f"**{r['status']}** at {r['t_end']:.3f} s"
        L.append(f"| {LABELS[r['controller']]} | {r['plant']} | {r['case']} | {st} | "
                 + " ".join(_e(x) for x in r["max_e"]) + f" | {_e(max(r['rms_e']))} | "
                 + " ".join(f"{x:.2f}" for x in r["max_tau_ratio"])
                 + f" | {100 * r['sat_any']:.1f} % |")
    L += ["", "The network on armctl's plant (last "
          f"{cfg['tail']:g} s; ‖μ‖ the lumped uncertainty the plant reports):", "",
          "| controller | case | network term RMS (N m) | max | ‖μ‖ RMS (N m) | max | "
          "‖S‖ range (FV) |", "|---|---|---|---|---|---|---|"]
    for r in results["runs"]:
        nt = r.get("network")
        if not nt:
            continue
        what = "‖ŴᵀS‖" if r["controller"] == "backstepping" else "FV robust network term"
        srange = (f"{nt['S_min']:.2e} – {nt['S_max']:.2e}" if "S_min" in nt else "—")
        L.append(f"| {LABELS[r['controller']]} ({what}) | {r['case']} | {_e(nt['net_rms'])} | "
                 f"{_e(nt['net_max'])} | {_e(nt['mu_rms'])} | {_e(nt['mu_max'])} | {srange} |")
    asked = [r for r in results["runs"] if r.get("asked")]
    if asked:
        L += ["", "What FV as designed asked for (armctl's plant; recomputed from its internals, "
              "max over the run, N m):", "",
              "| case | max \\|τ\\| asked, joints 1–7 | limits | recomputation check (N m) |",
              "|---|---|---|---|"]
        for r in asked:
            lim = results["config"].get("tau_max", [math.nan] * 7)
            L.append(f"| {r['case']} | " + " ".join(f"{x:.1f}" for x in r["asked"]["asked_max"])
                     + " | " + " ".join(f"{x:g}" for x in lim)
                     + f" | {r['asked']['check']:.1e} |")
    if results.get("centres"):
        L += ["", "Node count and centre placement (armctl's plant, nominal case):", "",
              "| controller | inputs | nodes N | centres | status | max \\|e\\| (rad) | network "
              "term RMS (N m) | ‖μ‖ RMS (N m) |", "|---|---|---|---|---|---|---|---|"]
        for c in results["centres"]:
            L.append(f"| {LABELS[c['controller']]} | {c['inputs']} | {c['nodes']} | "
                     f"{c['centres']} | "
                     f"{c['status']} | {_e(c['max_e'])} | {_e(c['net_rms'])} | "
                     f"{_e(c['mu_rms'])} |")
    if results.get("remark2"):
        L += ["", remark2_table(results)]
    return "\n".join(L)


def remark2_table(results: dict) -> str:
    """Remark 2 at n = 7: adaptive parameter counts and the measured step times."""
    r = results["remark2"]
    return "\n".join([
        f"Remark 2 at n = 7 (N = {r['nodes']}; {r['rounds']} interleaved rounds of "
        f"{r['steps']} steps of `try_step` from Python, median ns per call):", "",
        "| controller | adaptive parameters | step (ns) |", "|---|---|---|",
        f"| FV | {r['params_fv']} | {r['fv_ns']:.0f} |",
        f"| backstepping | N·n + 1 = {r['params_bs']} | {r['bs_ns']:.0f} |",
        "", f"Backstepping / FV step time: {r['ratio']:.3f} (difference "
        f"{r['bs_ns'] - r['fv_ns']:.0f} ns; the binding's per-call overhead is in both)."])


def replace_between(text: str, begin: str, end: str, body: str) -> str:
    """``text`` with what lies between the marker lines ``begin`` and ``end`` replaced."""
    pat = re.compile(re.escape(begin) + r".*?" + re.escape(end), re.S)
    if not pat.search(text):
        raise ValueError(f"marker {begin!r} ... {end!r} not found")
    return pat.sub(lambda _: f"{begin}\n{body}\n{end}", text)


def update_documents(results: dict, root: Path = ROOT) -> None:
    """Write the tables into docs/ROBOTS.md and the Remark 2 table into BENCHMARKS.md and
    bench/robot_study_notes.md (the source bench/make_report.py includes when it rewrites
    BENCHMARKS.md)."""
    for path, (b, e, body) in ((root / "docs" / "ROBOTS.md", (MARK_BEGIN, MARK_END,
                                                              tables(results))),
                               (root / "BENCHMARKS.md", (BENCH_BEGIN, BENCH_END,
                                                         remark2_table(results))),
                               (root / "bench" / "robot_study_notes.md",
                                (BENCH_BEGIN, BENCH_END, remark2_table(results)))):
        path.write_text(replace_between(path.read_text(), b, e, body))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m armctl.robot_study", description=__doc__.split(
        "\n")[0])
    ap.add_argument("--out", required=True, help="folder for the JSON, tables and figures")
    ap.add_argument("--duration", type=float, default=DURATION, help="seconds per run")
    ap.add_argument("--docs", action="store_true",
                    help="also write docs/figures/robots_*.png and the stored JSON, and "
                         "refresh the tables of docs/ROBOTS.md and BENCHMARKS.md")
    args = ap.parse_args(argv)
    from armctl import robot_study_figures as figs

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cpu0 = time.process_time()
    results, runs = run_study(args.duration, keep_runs=True)
    results["centres"] = centre_check(args.duration)
    results["remark2"] = remark2_timing()
    results["config"]["cpu_s"] = round(time.process_time() - cpu0, 1)
    (out / "robots_study.json").write_text(json.dumps(results, indent=1) + "\n")
    (out / "robots_tables.md").write_text(tables(results) + "\n")
    fig_dirs = [out] + ([ROOT / "docs" / "figures"] if args.docs else [])
    for d in fig_dirs:
        for path in figs.write_figures(results, runs, d):
            print(f"wrote {path}")
    if args.docs:
        STORED_JSON.write_text(json.dumps(results, indent=1) + "\n")
        update_documents(results)
        print("updated docs/ROBOTS.md, BENCHMARKS.md, " + str(STORED_JSON.relative_to(ROOT)))
    print(f"CPU {results['config']['cpu_s']} s; wrote {out / 'robots_study.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
