"""The CLI and API paths no other test exercised, each checked against what it promises.

``simulate --implementation reference``, ``--pdf``, ``--substeps``, ``--adaptive-law`` (its
estimates obey the chosen law sample by sample), ``armctl.simulate("zero")``,
``max_loop_gain``, ``status_name``, the baselines' state objects, ``sweep --processes``,
``sweep --no-resume`` and ``sweep --dask ADDRESS`` against a scheduler and a worker started
here as separate processes (127.0.0.1 only, shut down at the end). Short runs only.
"""

from __future__ import annotations

import copy
import json
import math
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import armctl.cli as cli
import armctl_core as core
import numpy as np
import pandas as pd
import pytest
from armctl import SimulationResult, simulate
from armctl import reference as R


def _simulate_cli(out: Path, *extra) -> dict:
    rc = cli.main(["simulate", "--controller", "fv", "--rate", "1000", "--duration", "0.3",
                   "--out", str(out), *extra])
    assert rc == 0
    return json.loads((out / "summary.json").read_text())


def test_simulate_implementation_reference(tmp_path):
    s = _simulate_cli(tmp_path, "--implementation", "reference", "--no-figures")
    assert s["scenario"]["implementation"] == "reference"
    assert s["metrics"]["implementation"] == "reference"
    r = SimulationResult.load_npz(next((tmp_path / "data").glob("*.npz")))
    assert r.implementation == "reference"
    direct = simulate("fv", implementation="reference", dt=1e-3, duration=0.3)
    np.testing.assert_array_equal(r.q, direct.q)


def test_simulate_pdf_writes_a_pdf_beside_each_png(tmp_path):
    s = _simulate_cli(tmp_path, "--pdf")
    figs = s["files"]["figures"]
    pngs = [f for f in figs if f.endswith(".png")]
    pdfs = [f for f in figs if f.endswith(".pdf")]
    assert pngs and len(pdfs) == len(pngs)
    for f in pdfs:
        assert (tmp_path / f).read_bytes()[:5] == b"%PDF-"
        assert (tmp_path / f).with_suffix(".png").is_file()


def test_simulate_substeps_reach_the_integrator(tmp_path):
    one = _simulate_cli(tmp_path / "one", "--substeps", "1", "--no-figures")
    assert one["scenario"]["substeps"] == 1
    r1 = SimulationResult.load_npz(next((tmp_path / "one" / "data").glob("*.npz")))
    np.testing.assert_array_equal(r1.q, simulate("fv", dt=1e-3, duration=0.3, substeps=1).q)
    r4 = simulate("fv", dt=1e-3, duration=0.3, substeps=4)
    diff = float(np.max(np.abs(r1.q - r4.q)))
    assert 0 < diff < 1e-3  # another integration of the same plant: close, not identical


@pytest.mark.parametrize("law", ["consistent", "printed"])
def test_simulate_adaptive_law_is_the_law_applied(tmp_path, law):
    s = _simulate_cli(tmp_path, "--adaptive-law", law, "--no-figures")
    assert s["scenario"]["gains"]["adaptive_law"] == law
    r = SimulationResult.load_npz(next((tmp_path / "data").glob("*.npz")))
    i = r.internals
    ns = np.linalg.norm(np.asarray(i["s"]), axis=1)
    phi = np.asarray(i["phi"])
    da, dth = np.diff(i["a_hat"]), np.diff(i["theta_hat"])
    dt = 1e-3
    # row k holds s_k and the estimates after the update at k
    if law == "consistent":  # θ̂̇ = 2‖s‖, â̇ = ‖s‖φ
        np.testing.assert_allclose(dth, dt * 2 * ns[1:], rtol=1e-9)
        np.testing.assert_allclose(da, dt * ns[1:] * phi[1:], rtol=1e-9)
    else:  # printed (19): â̇ = 2‖s‖, θ̂̇ = ‖s‖φ
        np.testing.assert_allclose(da, dt * 2 * ns[1:], rtol=1e-9)
        np.testing.assert_allclose(dth, dt * ns[1:] * phi[1:], rtol=1e-9)


@pytest.mark.parametrize("impl", ["core", "reference"])
def test_simulate_zero_controller_lets_the_arm_fall(impl):
    r = simulate("zero", implementation=impl, dt=1e-3, duration=0.5)
    assert r.ok and r.controller == "zero"
    assert np.all(r.tau == 0)
    # τ = 0: gravity and the disturbance F ω(0) = [30, 11] N m both push joint 1 down at first
    assert r.q[50, 0] < r.q[0, 0] - 1e-3
    # the plant obeys (1) with τ = 0: check q̈ at one sample against M⁻¹(−f − C q̇ − G)
    k = 200
    arm = R.ArmParams()
    qdd = R.forward_dynamics(arm, r.q[k], r.qd[k], np.zeros(2), r.f[k])
    fd = (r.qd[k + 1] - r.qd[k - 1]) / 2e-3
    np.testing.assert_allclose(fd, qdd, rtol=1e-3, atol=1e-3)


@pytest.mark.parametrize("lib", [core, R], ids=["core", "reference"])
def test_max_loop_gain_is_factor_lambda_min_over_dt(lib):
    nom = lib.nominal(lib.ArmParams(), 0.6)
    # λmin(M̄(q)) over a fine grid of q2 (M depends on q2 only)
    M = [np.asarray(lib.inertia(nom, [0.0, q2])) for q2 in np.linspace(-math.pi, math.pi, 2001)]
    lmin = min(np.linalg.eigvalsh(m)[0] for m in M)
    for dt, factor in ((1e-3, 1.0), (1e-4, 1.7)):
        assert lib.max_loop_gain(nom, dt, factor) == pytest.approx(factor * lmin / dt, rel=1e-9)
    assert lib.max_loop_gain(nom, 1e-3) == pytest.approx(lmin / 1e-3, rel=1e-9)


def test_status_name_of_every_status():
    names = {"ok", "non_finite_input", "invalid_dt", "non_finite_output", "diverged",
             "invalid_parameter", "out_of_range_input"}
    got = {core.status_name(getattr(core.Status, n)) for n in names}
    assert got == names
    for n in names:
        assert core.status_name(getattr(core.Status, n)) == n


@pytest.mark.parametrize("name", ["PD", "ComputedTorque"])
def test_baseline_state_objects(name):
    C = getattr(core, f"{name}Controller")
    c = C()
    assert isinstance(c.state, getattr(core, f"{name}State"))
    np.testing.assert_array_equal(c.state.last_tau, [0.0, 0.0])
    ref = core.ReferenceSample([0.1, 0.9], [1.0, 0.0], [0.0, -1.0])
    tau = np.array(c.step(0.0, [0.3, 0.7], [0.0, 0.0], ref, 1e-3))
    np.testing.assert_array_equal(c.state.last_tau, tau)
    snap = copy.copy(c.state)
    c.step(0.0, [0.5, 0.1], [0.2, 0.0], ref, 1e-3)
    assert not np.array_equal(c.state.last_tau, tau)
    np.testing.assert_array_equal(snap.last_tau, tau)  # the snapshot did not move
    c.state = snap  # restoring a state: the fault torque last_good uses it
    np.testing.assert_array_equal(c.state.last_tau, tau)
    c.params.safety.fault_torque = core.FaultTorque.last_good
    status, out = c.try_step(0.0, [math.nan, 0.7], [0.0, 0.0], ref, 1e-3)
    assert status == core.Status.non_finite_input
    np.testing.assert_array_equal(out, tau)
    c.reset()
    np.testing.assert_array_equal(c.state.last_tau, [0.0, 0.0])


# ---------------------------------------------------------------------------------------------
# sweep: process pool, resume off, Dask scheduler at an address
# ---------------------------------------------------------------------------------------------
SWEEP = ["sweep", "--controllers", "pd,fv", "--duration", "0.4", "--rate", "500,1000",
         "--no-progress", "--no-plots"]


def _table(out: Path) -> pd.DataFrame:
    return pd.read_csv(out / "runs.csv").sort_values("run_id").reset_index(drop=True)


@pytest.fixture(scope="module")
def threads_table(tmp_path_factory):
    out = tmp_path_factory.mktemp("threads")
    assert cli.main([*SWEEP, "--out", str(out), "--workers", "2"]) == 0
    t = _table(out)
    assert len(t) == 4 and (t["status"] == "ok").all()
    return t


def _same(a: pd.DataFrame, b: pd.DataFrame) -> None:
    pd.testing.assert_frame_equal(a.drop(columns=["message"]), b.drop(columns=["message"]),
                                  check_exact=True)


def test_sweep_processes(threads_table, tmp_path):
    assert cli.main([*SWEEP, "--out", str(tmp_path), "--workers", "2", "--processes"]) == 0
    _same(_table(tmp_path), threads_table)


def test_sweep_no_resume_recomputes(threads_table, tmp_path):
    assert cli.main([*SWEEP, "--out", str(tmp_path), "--workers", "1"]) == 0
    journal = tmp_path / "journal.csv"
    lines = journal.read_text().splitlines()
    head = lines[0].split(",")
    col = head.index("max_abs_e1")
    cells = lines[1].split(",")
    cells[col] = "123.0"  # a journal row that differs from what the run gives
    lines[1] = ",".join(cells)
    journal.write_text("\n".join(lines) + "\n")
    # resuming keeps the journal's row (nothing is rerun) ...
    assert cli.main([*SWEEP, "--out", str(tmp_path), "--workers", "1"]) == 0
    assert (_table(tmp_path)["max_abs_e1"] == 123.0).sum() == 1
    # ... --no-resume starts over and gives the true table back
    assert cli.main([*SWEEP, "--out", str(tmp_path), "--workers", "1", "--no-resume"]) == 0
    _same(_table(tmp_path), threads_table)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for_port(port: int, timeout: float) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    raise AssertionError(f"no Dask scheduler on 127.0.0.1:{port} after {timeout} s")


def test_sweep_on_a_separately_started_dask_scheduler(threads_table, tmp_path):
    dask = shutil.which("dask") or str(Path(sys.executable).parent / "dask")
    assert Path(dask).exists(), "the dask command (dask[distributed], a test dependency)"
    port, dash = _free_port(), _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    logs = tmp_path / "logs"
    logs.mkdir()
    procs = []
    try:
        procs.append(subprocess.Popen(
            [dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
             "--dashboard-address", f"127.0.0.1:{dash}"],
            stdout=open(logs / "scheduler.log", "w"), stderr=subprocess.STDOUT, env=env))
        _wait_for_port(port, 60)
        procs.append(subprocess.Popen(
            [dask, "worker", addr, "--nworkers", "1", "--nthreads", "2", "--host",
             "127.0.0.1", "--no-dashboard", "--local-directory", str(tmp_path / "w")],
            stdout=open(logs / "worker.log", "w"), stderr=subprocess.STDOUT, env=env))
        from distributed import Client

        with Client(addr, timeout=60) as client:
            client.wait_for_workers(1, timeout=120)
        out = tmp_path / "out"
        assert cli.main([*SWEEP, "--out", str(out), "--dask", addr]) == 0
        _same(_table(out), threads_table)
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


# ---------------------------------------------------------------------------------------------
# skip policy (conftest.py): under CI=true a missing required dependency fails the run
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("ci", ["true", ""])
def test_ci_run_fails_without_a_required_dependency(tmp_path, ci):
    # a plugin that makes Pinocchio unimportable before the session starts
    (tmp_path / "block_pinocchio.py").write_text("import sys\nsys.modules['pinocchio'] = None\n")
    root = Path(__file__).resolve().parents[2]
    env = dict(os.environ, CI=ci,
               PYTHONPATH=os.pathsep.join([str(tmp_path), *(p for p in sys.path if p)]))
    p = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "block_pinocchio",
                        "-p", "no:cacheprovider", "tests/studies/test_metrics_known.py",
                        "-k", "rms"],
                       cwd=root, env=env, capture_output=True, text=True, timeout=300)
    if ci:
        assert p.returncode == 3, p.stdout + p.stderr
        assert "required test dependencies missing: pinocchio" in p.stdout + p.stderr
    else:
        assert p.returncode == 0, p.stdout + p.stderr
