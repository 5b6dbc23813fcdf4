"""The Panda study (armctl.robot_study): its metrics on short runs against numbers computed
here from the arrays and from the Panda's published limits, the same disturbance on both
plants, the table generator, the figures' labels, and that the generated parts of
docs/ROBOTS.md and BENCHMARKS.md are what the module makes of its stored JSON."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from armctl import robot_study as rs
from armctl import robot_study_figures as rsf
from armctl.robots import load_robot

#: The Panda's joint torque limits (Franka's data sheet), written out independently of the URDF.
PANDA_TAU_MAX = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])
SHORT = 0.5  # s
REPO = Path(__file__).resolve().parents[2]  # the checkout (the package may be installed)


@pytest.fixture(scope="module")
def panda():
    return load_robot("panda")


@pytest.fixture(scope="module")
def short_runs(panda):
    """Every controller on armctl's plant and FV on MuJoCo, 0.5 s, nominal case."""
    runs = {f"{c}/armctl/nominal": rs.run_one(c, "armctl", 0.0, SHORT, panda)
            for c in rs.CONTROLLERS}
    runs["fv/mujoco/nominal"] = rs.run_one("fv", "mujoco", 0.0, SHORT, panda)
    return runs


def desired(panda, t):
    """x_d of the study written out: 0.2 sin(t + phase_i) + q_mid_i, phase pi/2 on odd joints."""
    phase = np.array([0.0, math.pi / 2] * 3 + [0.0])
    return 0.2 * np.sin(t[:, None] + phase) + panda.q_mid


def test_the_trajectory_stays_within_the_joint_limits(panda):
    t = np.linspace(0.0, 2 * math.pi, 2001)
    x = desired(panda, t)
    assert np.all(x > panda.lower_position_limit) and np.all(x < panda.upper_position_limit)
    margin = min(np.min(x - panda.lower_position_limit), np.min(panda.upper_position_limit - x))
    assert rs.check_trajectory(panda) == pytest.approx(margin, abs=1e-6)


@pytest.mark.parametrize("key", [f"{c}/armctl/nominal" for c in rs.CONTROLLERS]
                         + ["fv/mujoco/nominal"])
def test_metrics_match_the_arrays(panda, short_runs, key):
    run = short_runs[key]
    assert run["status"] == "ok"
    t = run["t"]
    assert len(t) == round(SHORT / rs.DT) + 1 and run["q"].shape == (len(t), 7)
    np.testing.assert_allclose(run["xd"], desired(panda, t), atol=1e-12)
    tail = 0.2
    m = rs.metrics(run, tail=tail)
    rows = [k for k in range(len(t)) if t[k] > SHORT - tail + 1e-9]  # the last tail/dt periods
    assert len(rows) == round(tail / rs.DT)
    e = run["q"][rows] - desired(panda, t[rows])
    for i in range(7):
        assert m["max_e"][i] == pytest.approx(max(abs(e[:, i])), rel=1e-9)
        assert m["rms_e"][i] == pytest.approx(math.sqrt(sum(e[:, i] ** 2) / len(rows)), rel=1e-9)
        ratio = max(abs(run["tau"][:, i])) / PANDA_TAU_MAX[i]
        assert m["max_tau_ratio"][i] == pytest.approx(ratio, rel=1e-12)
        assert ratio <= 1.0 + 1e-12  # the safety layer enforces the Panda's limits
        hits = sum(1 for k in range(len(t)) if abs(run["tau"][k, i]) >= PANDA_TAU_MAX[i] - 1e-6)
        assert m["sat_share"][i] == pytest.approx(hits / len(t))
    assert m["sat_any"] >= max(m["sat_share"])


def test_a_saturating_run_is_counted(panda):
    """A torque limit far below what the law asks: every period saturates and is counted."""
    import armctl_core as core

    ctrl = rs.make_controller("pd", panda)
    p = ctrl.params
    safety = p.safety
    safety.tau_max = np.full(7, 0.5)
    p.safety = safety
    ctrl = core.PDController7(p)
    ref = rs.reference(panda)
    q0 = np.asarray(ref.sample(0.0).xd)
    out = core.simulate(ctrl, panda.core_model(), core.DisturbanceParams7(), ref,
                        core.SimSettings7(dt=rs.DT, duration=0.1, q0=q0, qd0=np.zeros(7)))
    run = {"t": out["t"], "q": out["q"], "xd": out["xd"], "tau": out["tau"],
           "status": out["status"], "tau_max": np.full(7, 0.5)}
    m = rs.metrics(run)
    assert np.max(np.abs(out["tau"])) == pytest.approx(0.5)
    assert m["sat_any"] > 0.9 and max(m["max_tau_ratio"]) == pytest.approx(1.0)


def test_both_plants_see_the_same_disturbance_and_mujoco_tracks_alike(short_runs):
    a, b = short_runs["fv/armctl/nominal"], short_runs["fv/mujoco/nominal"]
    assert np.max(np.abs(a["f"])) > 0.1
    np.testing.assert_allclose(b["f"], a["f"], atol=1e-9)
    # MuJoCo's damping and friction loss are small against the torques: same error to 20 %
    ea = np.max(np.abs(a["q"] - a["xd"]), axis=0)
    eb = np.max(np.abs(b["q"] - b["xd"]), axis=0)
    np.testing.assert_allclose(eb, ea, rtol=0.2)


def test_network_terms_from_the_internals(short_runs):
    bs = short_runs["backstepping/armctl/nominal"]
    nt = rs.network_terms("backstepping", bs, tail=0.2)
    rows = bs["t"] > SHORT - 0.2 + 1e-9
    ws = np.sqrt((bs["nn_output"][rows] ** 2).sum(axis=1))
    mu = np.sqrt((bs["mu"][rows] ** 2).sum(axis=1))
    assert nt["net_max"] == pytest.approx(ws.max()) and nt["mu_max"] == pytest.approx(mu.max())
    fv = short_runs["fv/armctl/nominal"]
    nt = rs.network_terms("fv", fv, tail=0.2)
    # the FV network term of (19) is bounded by a_hat phi (it is that times a factor < 1)
    assert nt["net_max"] <= np.max(fv["a_phi"][fv["t"] > SHORT - 0.2 + 1e-9]) + 1e-12
    assert nt["S_min"] >= 0.0 and nt["S_max"] <= math.sqrt(7)  # ||S|| of 7 Gaussians
    assert rs.network_terms("pd", short_runs["pd/armctl/nominal"]) is None
    assert rs.network_terms("fv", short_runs["fv/mujoco/nominal"]) is None  # no mu there


def test_what_fv_asked_for_is_the_applied_torque_where_nothing_saturates(short_runs):
    run = short_runs["fv/armctl/nominal"]
    asked = rs.fv_requested(run)
    assert asked["check"] < 1e-9
    sat = np.any(np.abs(run["tau"]) >= run["tau_max"] * (1 - 1e-9), axis=1)
    if not sat.any():
        np.testing.assert_allclose(asked["asked_max"], np.max(np.abs(run["tau"]), axis=0),
                                   rtol=1e-12)
    assert rs.fv_requested(short_runs["pd/armctl/nominal"]) is None


def fake_results():
    run = {"controller": "fv", "plant": "armctl", "case": "nominal", "status": "ok",
           "t_end": 10.0, "max_e": [0.0123, 2e-4, 3e-3, 4e-3, 5e-3, 6e-3, 7e-3],
           "rms_e": [1e-3] * 7, "max_tau_ratio": [0.5, 0.25, 1.0, 0.1, 0.2, 0.3, 0.4],
           "sat_share": [0.0] * 7, "sat_any": 0.125,
           "network": {"mu_rms": 3.5, "mu_max": 7.0, "net_rms": 0.25, "net_max": 0.5,
                       "a_phi_mean": 1.0, "S_min": 0.001, "S_max": 0.002}}
    bad = {**run, "controller": "computed_torque", "plant": "mujoco", "status": "diverged",
           "t_end": 1.234}
    bad.pop("network")
    return {"config": {"duration": 10.0, "dt": 1e-3, "tail": 5.0},
            "runs": [run, bad],
            "remark2": {"rounds": 3, "steps": 10, "nodes": 7, "params_fv": 2, "params_bs": 50,
                        "fv_ns": 3000.4, "bs_ns": 3300.0, "ratio": 1.1}}


def test_the_table_generator():
    text = rs.tables(fake_results())
    row = next(line for line in text.splitlines() if line.startswith("| FV as designed | armctl"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[3] == "ok"
    assert cells[4].split() == ["0.012", "2.00e-04", "3.00e-03", "4.00e-03", "5.00e-03",
                                "6.00e-03", "7.00e-03"]
    assert cells[6].split()[2] == "1.00" and cells[7] == "12.5 %"
    assert "**diverged** at 1.234 s" in text
    assert "| FV as designed (FV robust network term) | nominal | 0.250 | 0.500 | 3.500 |" in text
    assert "| backstepping | N·n + 1 = 50 | 3300 |" in text and "| FV | 2 | 3000 |" in text


def test_replace_between_markers():
    text = f"a\n{rs.MARK_BEGIN}\nold\n{rs.MARK_END}\nb\n"
    assert rs.replace_between(text, rs.MARK_BEGIN, rs.MARK_END, "new") == \
        f"a\n{rs.MARK_BEGIN}\nnew\n{rs.MARK_END}\nb\n"
    with pytest.raises(ValueError, match="not found"):
        rs.replace_between("no markers", rs.MARK_BEGIN, rs.MARK_END, "x")


def test_every_figure_has_labelled_axes_with_units(short_runs):
    results = {"runs": [{"controller": "fv", "plant": "armctl", "case": "nominal",
                         **rs.metrics(short_runs["fv/armctl/nominal"])}]}
    figs = rsf.figures(results, short_runs)
    assert [name for name, _ in figs] == [f"robots_{c}.png" for c in rs.CONTROLLERS] + [
        "robots_comparison.png"]
    unit = re.compile(r"\((rad|N·m|s|1)\)")
    for name, fig in figs:
        for ax in fig.axes:
            assert unit.search(ax.get_ylabel()), (name, ax.get_ylabel())
            if ax.get_subplotspec().is_last_row():
                assert ax.get_xlabel(), (name, "x label")
                assert unit.search(ax.get_xlabel()) or ax.get_xlabel() == "controller"
    log_axes = [ax for ax in figs[1][1].axes if ax.get_yscale() == "log"]
    assert len(log_axes) == 2  # the error rows of both plants


def test_the_documents_are_generated_from_the_stored_json():
    """Staleness check: the tables between the markers of docs/ROBOTS.md and BENCHMARKS.md
    are what the module generates from docs/figures/robots_study.json, and the figures exist
    (PNG, at most 150 kB)."""
    results = json.loads((REPO / "docs" / "figures" / "robots_study.json").read_text())
    doc = (REPO / "docs" / "ROBOTS.md").read_text()
    inner = doc.split(rs.MARK_BEGIN + "\n", 1)[1].split("\n" + rs.MARK_END, 1)[0]
    assert inner == rs.tables(results)
    bench = (REPO / "BENCHMARKS.md").read_text()
    inner = bench.split(rs.BENCH_BEGIN + "\n", 1)[1].split("\n" + rs.BENCH_END, 1)[0]
    assert inner == rs.remark2_table(results)
    assert {(r["controller"], r["plant"], r["case"]) for r in results["runs"]} == {
        (c, p, k) for c in rs.CONTROLLERS for p in rs.PLANTS for k in rs.CASES}
    for name in [f"robots_{c}.png" for c in rs.CONTROLLERS] + ["robots_comparison.png"]:
        path = REPO / "docs" / "figures" / name
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        assert path.stat().st_size <= 150_000, (name, path.stat().st_size)
        assert f"figures/{name}" in doc, name


def test_remark2_counts_and_timing(panda):
    """2 adaptive parameters (a_hat, theta_hat) against N n + 1 = 50 (W_hat N x n, theta_hat),
    read from the controllers' states; the timing runs and returns positive medians (speed is
    recorded in BENCHMARKS.md, never asserted)."""
    bs = rs.make_controller("backstepping", panda)
    fv = rs.make_controller("fv", panda)
    assert np.asarray(bs.state.W_hat).size + 1 == 50
    assert {"a_hat", "theta_hat"} <= set(dir(fv.state))
    r = rs.remark2_timing(rounds=2, steps=50, log=lambda *_: None)
    assert (r["params_fv"], r["params_bs"], r["steps"]) == (2, 50, 51)
    assert r["fv_ns"] > 0 and r["bs_ns"] > 0
