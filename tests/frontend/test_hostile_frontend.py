"""Hostile and careless input to the front end: scenario and study files, sweeps, the CLI.

Every case here was once mishandled (a traceback, a silent coercion, a lost table, a reset
journal); each test states what must hold instead: one line on stderr naming the file and
the key, a non-zero exit, nothing created before the input is checked, finished rows kept.
Most cases call ``armctl.cli.main([...])`` in-process (stderr captured); the ones about
signals and what a user's terminal shows run ``python -m armctl.cli`` in a subprocess.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

try:
    import armctl.cli as cli
except ImportError:  # a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
    import armctl.cli as cli

import armctl
from armctl import scenario
from armctl import sweep as S


def run_main(capsys, *args: str) -> tuple[int, list[str]]:
    """``armctl ARGS`` in this process: (exit status, non-empty stderr lines)."""
    code = cli.main(list(args))
    err = capsys.readouterr().err
    return code, [ln for ln in err.splitlines() if ln.strip()]


def one_line(capsys, *args: str, expect: tuple[str, ...], code: int = 2) -> str:
    status, lines = run_main(capsys, *args)
    assert status == code, lines
    assert len(lines) == 1, lines
    assert "Traceback" not in lines[0]
    for text in expect:
        assert text in lines[0], lines[0]
    return lines[0]


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    env.pop(cli.DEBUG_ENV, None)
    return env


def _cli(*args: str, cwd=None, timeout=300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "armctl.cli", *args], capture_output=True,
                          text=True, cwd=cwd, env=_env(), timeout=timeout)


# ------------------------------------------------------------------------------------------
# Files: nesting, size, encoding, wrong types (the section 6)


def deep_array(depth: int) -> str:
    return "a = " + "[" * depth + "]" * depth + "\n"


@pytest.mark.parametrize("depth", [5000, 200, scenario.MAX_DEPTH + 1])
@pytest.mark.parametrize("command, option", [("simulate", "--scenario"), ("sweep", "--study")])
def test_deeply_nested_scenario_or_study_is_one_line(capsys, tmp_path, command, option, depth):
    f = tmp_path / "deep.toml"
    f.write_text(deep_array(depth))
    one_line(capsys, command, option, str(f), "--out", str(tmp_path / "o"),
             expect=(str(f), "nested deeper than"))
    assert not (tmp_path / "o").exists()


def test_nesting_at_the_limit_is_parsed(tmp_path):
    f = tmp_path / "ok.toml"
    f.write_text(deep_array(scenario.MAX_DEPTH - 1))
    assert "a" in scenario.read_toml_file(f)


def test_oversized_and_binary_files(capsys, tmp_path):
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * scenario.MAX_FILE_BYTES + "\n")
    one_line(capsys, "simulate", "--scenario", str(big), "--out", str(tmp_path / "o"),
             expect=(str(big), "larger than"))
    binary = tmp_path / "bin.toml"
    binary.write_bytes(bytes(range(256)) * 4)
    for cmd in (["simulate", "--scenario"], ["sweep", "--study"]):
        one_line(capsys, *cmd, str(binary), "--out", str(tmp_path / "o"),
                 expect=(str(binary), "not UTF-8"))
    folder = tmp_path / "dir.toml"
    folder.mkdir()
    one_line(capsys, "simulate", "--scenario", str(folder), "--out", str(tmp_path / "o"),
             expect=(str(folder), "cannot read"))
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("text, key", [
    ("study = 5\n", "study"),
    ("parameters = 5\n", "parameters"),
    ("gains = 5\n", "gains"),
    ("[gains]\nfv = 5\n", "gains.fv"),
    ("[gains.fv]\nr1 = \"ten\"\n", "gains.fv.r1"),
    ("[gains.fv]\nadaptive_law = 3\n", "gains.fv.adaptive_law"),
    ("controllers = \"pd\"\n", "controllers"),
    ("controllers = [1, 2]\n", "controllers"),
    ("mode = 5\n", "mode"),
    ("runs = 2.5\n", "runs"),
    ("runs = \"3\"\n", "runs"),
    ("seed = -1\n", "seed"),
    ("substeps = 2.5\n", "substeps"),
    ("substeps = true\n", "substeps"),
    ("duration = \"20\"\n", "duration"),
    ("[parameters]\nn_nodes = 7.9\n", "parameters.n_nodes"),
    ("[parameters]\nn_nodes = \"7\"\n", "parameters.n_nodes"),
    ("[parameters]\nn_nodes = [5, 7.5]\n", "parameters.n_nodes"),
    ("[parameters]\nn_nodes = {low = 5, high = 8, num = 3}\n", "parameters.n_nodes"),
    ("[parameters]\nrate_hz = 0\n", "parameters.rate_hz"),
    ("[parameters]\nrate_hz = [1000, -5]\n", "parameters.rate_hz"),
    ("[parameters]\nknown_fraction = 0\n", "parameters.known_fraction"),
    ("[parameters]\nknown_fraction = true\n", "parameters.known_fraction"),
    ("[parameters]\nq0_1 = nan\n", "parameters.q0_1"),
    ("[parameters.q0_1]\nlow = 0\nhigh = 1\nnum = 1.5\n", "parameters.q0_1.num"),
    ("[study]\nmode = \"grid\"\nruns = 3\n[study.x]\ny = 1\n", "study"),
])
def test_wrong_types_in_a_study_file_name_file_and_key(capsys, tmp_path, text, key):
    f = tmp_path / "study.toml"
    f.write_text(text)
    line = one_line(capsys, "sweep", "--study", str(f), "--out", str(tmp_path / "o"),
                    expect=(str(f),))
    assert f"{key}" in line.split(str(f), 1)[1], line
    assert not (tmp_path / "o").exists()
    with pytest.raises(ValueError, match=key.replace(".", r"\.")):
        S.study_from_args(_sweep_args(["--study", str(f)]))


def _sweep_args(argv):
    import argparse

    p = argparse.ArgumentParser()
    S.add_arguments(p)
    return p.parse_args(argv)


def test_a_bad_option_is_not_blamed_on_the_study_file(capsys, tmp_path):
    f = tmp_path / "study.toml"
    f.write_text("controllers = [\"pd\"]\nduration = 1.0\n")
    line = one_line(capsys, "sweep", "--study", str(f), "--rate-hz", "0", "--out",
                    str(tmp_path / "o"), expect=("parameters.rate_hz", "> 0"))
    assert str(f) not in line


@pytest.mark.parametrize("text, key", [
    ("nodes = 7.9\n", "nodes"),
    ("nodes = 7.0\n", "nodes"),
    ("nodes = \"7\"\n", "nodes"),
    ("substeps = 2.5\n", "substeps"),
    ("substeps = 2000000\n", "substeps: at most 1000000"),
    ("controller = \"fv\"\nhardened = \"no\"\n", "hardened"),
    ("controller = \"fv\"\nhardened = 0\n", "hardened"),
    ("known_fraction = 0\n", "known_fraction: must be in (0, 1]"),
    ("known_fraction = -0.0\n", "known_fraction"),
    ("controller = 5\n", "controller"),
    ("q0 = \"ab\"\n", "q0"),
    ("q0 = {a = 1, b = 2}\n", "q0"),
    ("gains = 5\n", "gains"),
    ("controller = \"fv\"\n[gains]\nr1 = true\n", "gains.r1"),
    ("controller = \"fv\"\n[gains]\nadaptive_law = 1\n", "gains.adaptive_law"),
    ("duration = 1e6\nrate = 1e4\n", "duration"),
    ("duration = 1e308\n", "duration"),
    ("dt = 1e-320\n", "dt"),
    ("width = 99999999999999999999999999999999999999999999999999999999999999999999999999"
     "99999999999999999999999999999999999999999999999999999999999999999999999999999999"
     "99999999999999999999999999999999999999999999999999999999999999999999999999999999"
     "99999999999999999999999999999999999999999999999999999999999999999999999999999999"
     "9999999\n", "width"),
])
def test_no_silent_coercion_in_scenarios(capsys, tmp_path, text, key):
    f = tmp_path / "sc.toml"
    f.write_text(text)
    line = one_line(capsys, "simulate", "--scenario", str(f), "--out", str(tmp_path / "o"),
                    expect=(str(f), key))
    assert not (tmp_path / "o").exists(), line


def test_known_fraction_zero_refused_by_the_cli_option(capsys, tmp_path):
    one_line(capsys, "simulate", "--known-fraction", "0", "--out", str(tmp_path / "o"),
             expect=("known_fraction: must be in (0, 1]",))
    assert not (tmp_path / "o").exists()


def test_sweep_cli_integer_parameter_is_not_truncated(capsys, tmp_path):
    one_line(capsys, "sweep", "--n-nodes", "7.9", "--out", str(tmp_path / "o"),
             expect=("--n-nodes",))
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("text, key, limit", [
    ("mode = \"grid\"\n[parameters]\nq0_1 = {low = 0, high = 1, num = 100000000}\n",
     "parameters.q0_1.num", str(S.MAX_RUNS)),
    ("mode = \"random\"\nruns = 1e20\n", "runs", "integer"),
    ("mode = \"random\"\nruns = 100000000000000000000\n", "runs", str(S.MAX_RUNS)),
    ("mode = \"grid\"\n[parameters]\nq0_1 = {low = 0, high = 1, num = 1000}\n"
     "q0_2 = {low = 0, high = 1, num = 1000}\n", "parameters.q0_1,q0_2", str(S.MAX_RUNS)),
    ("duration = 1e6\n[parameters]\nrate_hz = [1000, 10000]\n", "parameters.rate_hz", "1e+09"),
])
def test_absurd_study_sizes_refused_up_front(capsys, tmp_path, text, key, limit):
    f = tmp_path / "study.toml"
    f.write_text(text)
    t0 = time.perf_counter()
    one_line(capsys, "sweep", "--study", str(f), "--out", str(tmp_path / "o"),
             expect=(str(f), key, limit))
    assert time.perf_counter() - t0 < 5  # refused before any list is built (not a speed test:
    # building 1e8 grid points takes minutes and gigabytes, so this catches a late check)
    assert not (tmp_path / "o").exists()


def test_report_on_an_incomplete_summary(capsys, tmp_path):
    f = tmp_path / "summary.json"
    f.write_text(json.dumps({"runs": {"fv_1kHz": 5}, "files": {}}))
    one_line(capsys, "report", str(f), "--docs", str(tmp_path / "d"), expect=(str(f),))


def test_report_on_json_without_files(capsys, tmp_path):
    f = tmp_path / "summary.json"
    f.write_text(json.dumps({"runs": {}}))
    one_line(capsys, "report", str(f), "--docs", str(tmp_path / "d"),
             expect=(str(f), "'files'"))
    f.write_text("[" * 100000 + "]" * 100000)
    one_line(capsys, "report", str(f), "--docs", str(tmp_path / "d"), expect=(str(f),))
    f.write_text(json.dumps([1, 2]))
    one_line(capsys, "report", str(f), "--docs", str(tmp_path / "d"),
             expect=(str(f), "not a JSON object"))
    assert not (tmp_path / "d").exists()


# ------------------------------------------------------------------------------------------
# Sweeps: state files, up-front checks (section 9)

SMALL = ["--controllers", "pd,zero", "--rate-hz", "500,1000", "--duration", "0.2",
         "--no-progress", "--no-plots"]


def small_sweep(capsys, out: Path, *extra: str) -> int:
    code, _ = run_main(capsys, "sweep", *SMALL, *extra, "--out", str(out))
    return code


def test_corrupt_study_json_and_journal_name_the_file(capsys, tmp_path):
    out = tmp_path / "o"
    assert small_sweep(capsys, out) == 0
    sf, jf = out / S.STUDY_FILE, out / S.JOURNAL
    good_sf, good_jf = sf.read_bytes(), jf.read_bytes()
    for bad in (b"{not json", b"\xff\xfe\x00binary", b"[1, 2]", b"[" * 50000):
        sf.write_bytes(bad)
        one_line(capsys, "sweep", *SMALL, "--out", str(out), expect=(str(sf),))
    sf.write_bytes(good_sf)
    header = good_jf.split(b"\n", 1)[0]
    for bad in (b"\xff\xfe\x00binary\n", b"a,b,c\n1,2,3\n",
                header + b"\n" + b"x," * (len(S.COLUMNS) - 1) + b"x\n"):
        jf.write_bytes(bad)
        one_line(capsys, "sweep", *SMALL, "--out", str(out), expect=(str(jf),))
    jf.write_bytes(good_jf)  # restored: the sweep resumes and reuses every row
    assert small_sweep(capsys, out) == 0


def test_deleting_study_json_never_resets_the_journal(capsys, tmp_path):
    out = tmp_path / "o"
    assert small_sweep(capsys, out) == 0
    journal = (out / S.JOURNAL).read_bytes()
    (out / S.STUDY_FILE).unlink()
    one_line(capsys, "sweep", *SMALL, "--out", str(out),
             expect=(str(out / S.STUDY_FILE), "missing", "--no-resume"))
    assert (out / S.JOURNAL).read_bytes() == journal  # untouched
    assert not (out / S.STUDY_FILE).exists()
    assert small_sweep(capsys, out, "--no-resume") == 0  # the explicit way to start over


def test_journal_row_of_a_foreign_run_is_refused(capsys, tmp_path):
    out = tmp_path / "o"
    assert small_sweep(capsys, out) == 0
    jf = out / S.JOURNAL
    lines = jf.read_text().splitlines()
    n = len(lines) - 1
    cells = lines[1].split(",")
    cells[0] = str(n + 90)  # a run id the study does not have
    jf.write_text("\n".join(lines + [",".join(cells)]) + "\n")
    one_line(capsys, "sweep", *SMALL, "--out", str(out),
             expect=(str(jf), f"run_id {n + 90}", "not a run of this study"))
    cells = lines[1].split(",")
    cells[2] = "fv" if cells[2] != "fv" else "pd"  # the right id, another controller
    jf.write_text("\n".join(lines[:1] + [",".join(cells)]) + "\n")
    one_line(capsys, "sweep", *SMALL, "--out", str(out), expect=(str(jf), "run_id"))
    table = S.run_sweep(S.study_from_args(_sweep_args(SMALL)), out, resume=False,
                        progress=False, plots=False).table
    assert len(table) == n  # never n + 1 rows


@pytest.mark.parametrize("args, expect", [
    (["--rate-hz", "0"], ("parameters.rate_hz", "> 0")),
    (["--rate-hz", "100,0"], ("parameters.rate_hz",)),
    (["--workers", "-1"], ("--workers",)),
    (["--workers", "0"], ("--workers",)),
    (["--known-fraction", "0"], ("parameters.known_fraction", "(0, 1]")),
    (["--known-fraction", "0:1:3"], ("parameters.known_fraction",)),
    (["--substeps", "-1"], ("substeps",)),  # 0 is the rate rule, accepted
    (["--runs", "0", "--mode", "random"], ("runs",)),
    (["--runs", "1000000000", "--mode", "random"], ("runs", str(S.MAX_RUNS))),
    (["--duration", "inf"], ("duration",)),
    (["--duration", "1e7"], ("parameters.rate_hz", "1e+09")),
    (["--t-from", "nan"], ("t_from",)),
    (["--seed", "-3"], ("seed",)),
    (["--rate-hz", "1e-3"], ("parameters.rate_hz", "one control period")),
    (["--workers", "100000"], ("--workers",)),
    (["--dask", ""], ("--dask",)),
])
def test_bad_sweep_options_refused_before_anything_is_created(capsys, tmp_path, args,
                                                              expect):
    out = tmp_path / "o"
    one_line(capsys, "sweep", "--controllers", "pd", *args, "--out", str(out), expect=expect)
    assert not out.exists()


def test_empty_out_is_refused(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for cmd in (["sweep", "--controllers", "pd"], ["simulate"], ["paper"]):
        one_line(capsys, *cmd, "--out", "", expect=("--out", "empty"))
        one_line(capsys, *cmd, "--out", "  ", expect=("--out", "empty"))
    assert list(tmp_path.iterdir()) == []  # nothing written into the current folder
    with pytest.raises(ValueError, match="out_dir"):
        S.run_sweep({"controllers": ["pd"], "duration": 0.1}, "", progress=False)
    with pytest.raises(ValueError, match="workers"):
        S.run_sweep({"controllers": ["pd"], "duration": 0.1}, tmp_path / "x", workers=-1,
                    progress=False)
    assert not (tmp_path / "x").exists()


def test_out_that_is_a_file(capsys, tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    one_line(capsys, "sweep", "--controllers", "pd", "--out", str(f),
             expect=(str(f), "not a folder"))
    assert f.read_text() == "x"


def test_paper_report_docs_checked_before_running(capsys, tmp_path):
    f = tmp_path / "docs.md"
    f.write_text("mine")
    out = tmp_path / "o"
    t0 = time.perf_counter()
    one_line(capsys, "paper", "--report", "--docs", str(f), "--out", str(out),
             expect=("--docs", str(f), "not a folder"))
    assert time.perf_counter() - t0 < 5  # the study did not run (it takes several seconds)
    assert not out.exists() and f.read_text() == "mine"
    one_line(capsys, "paper", "--report", "--docs", str(f / "sub"), "--out", str(out),
             expect=("--docs",))
    one_line(capsys, "paper", "--duration", "2e5", "--out", str(out),
             expect=("--duration", "control periods"))
    assert not out.exists()


def _wait_for_rows(path: Path, n: int, proc, timeout: float = 120.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if path.exists() and len(path.read_text().splitlines()) > n:
            return
        if proc.poll() is not None:
            raise AssertionError(f"sweep ended early: {proc.communicate()}")
        time.sleep(0.02)
    raise AssertionError("no journal rows in time")


@pytest.mark.parametrize("n_signals, pool", [(1, "threads"), (2, "threads"), (3, "threads"),
                                             (2, "processes")])
def test_sigints_keep_finished_rows_and_print_the_resume_command(tmp_path, n_signals, pool):
    """Ctrl-C (and a second, and a third, 50 ms apart) during a sweep: exit 130, one
    'interrupted' line with the resume command, runs.csv/parquet hold every journaled row;
    the printed command resumes and completes the study."""
    out = tmp_path / "o"
    args = ["sweep", "--controllers", "pd,computed_torque", "--rate-hz", "10000",
            "--q0-1", ",".join(f"{0.01 * i:.2f}" for i in range(30)), "--duration", "4",
            "--workers", "1", "--no-progress", "--no-plots", "--no-resume", "--out", str(out)]
    if pool == "processes":
        args.append("--processes")
    # a session of its own, so the signal goes to the whole process group (workers too) as
    # a terminal's Ctrl-C does
    proc = subprocess.Popen([sys.executable, "-m", "armctl.cli", *args], env=_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    _wait_for_rows(out / S.JOURNAL, 1, proc)
    for _ in range(n_signals):
        os.killpg(proc.pid, signal.SIGINT)
        time.sleep(0.05)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "Traceback" not in stdout
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "to resume: armctl sweep" in lines[0], stderr
    command = lines[0].split("to resume: armctl ", 1)[1]
    assert "--no-resume" not in command  # resuming must not start over
    journal = S.table_from_journal(out / S.JOURNAL)
    assert 1 <= len(journal) < 60
    import pandas as pd

    for table in (pd.read_csv(out / "runs.csv"), pd.read_parquet(out / "runs.parquet")):
        assert sorted(table["run_id"]) == sorted(journal["run_id"])
    import shlex

    p = _cli(*shlex.split(command))
    assert p.returncode == 0, p.stderr
    assert f"({len(journal)} reused" in p.stdout
    assert len(pd.read_parquet(out / "runs.parquet")) == 60


def test_an_exception_in_the_loop_still_writes_the_tables(tmp_path):
    study = S.study_from_args(_sweep_args(SMALL))
    seen = []

    def stop(row):
        seen.append(row["run_id"])
        if len(seen) == 2:
            raise RuntimeError("caller's callback failed")

    with pytest.raises(RuntimeError, match="callback"):
        S.run_sweep(study, tmp_path / "o", workers=1, progress=False, plots=False, on_row=stop)
    import pandas as pd

    table = pd.read_parquet(tmp_path / "o" / "runs.parquet")
    assert sorted(table["run_id"]) == sorted(seen)


# ------------------------------------------------------------------------------------------
# main(): every failure is one line and an exit code


@pytest.mark.parametrize("exc, code, text", [
    (KeyboardInterrupt(), 130, "interrupted"),
    (MemoryError(), 1, "out of memory"),
    (RecursionError("deep"), 2, "nested too deeply"),
    (TypeError("x: bad type"), 2, "x: bad type"),
    (KeyError("files"), 1, "unexpected KeyError"),
    (RuntimeError("boom\nsecond line"), 1, "boom second line"),
    (PermissionError(13, "Permission denied", "/x/y"), 1, "/x/y: Permission denied"),
])
def test_main_turns_every_error_into_one_line(capsys, monkeypatch, exc, code, text):
    def boom(args):
        raise exc

    monkeypatch.setattr(cli, "cmd_simulate", boom)
    monkeypatch.delenv(cli.DEBUG_ENV, raising=False)
    _route_simulate_to(monkeypatch, boom)
    one_line(capsys, "simulate", expect=(text,), code=code)


def _route_simulate_to(monkeypatch, func) -> None:
    """Make `armctl simulate` call ``func`` (the parser is rebuilt on each main())."""
    parser = cli.build_parser

    def patched():
        p = parser()
        p._subparsers._group_actions[0].choices["simulate"].set_defaults(func=func)
        return p

    monkeypatch.setattr(cli, "build_parser", patched)


def test_debug_env_shows_the_traceback(monkeypatch):
    monkeypatch.setenv(cli.DEBUG_ENV, "1")

    def boom(args):
        raise RuntimeError("boom")

    _route_simulate_to(monkeypatch, boom)
    with pytest.raises(RuntimeError, match="boom"):
        cli.main(["simulate"])


def test_memory_blowup_through_the_cli_is_one_line(tmp_path):
    """A run whose output does not fit is refused or fails in one line (never the
    18-line _ArrayMemoryError traceback), also under an address-space limit."""
    import resource

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))

    p = subprocess.run([sys.executable, "-m", "armctl.cli", "simulate", "--controller", "pd",
                        "--duration", "2e5", "--no-figures", "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, env=_env(), timeout=300,
                       preexec_fn=limit)
    assert p.returncode != 0
    assert "Traceback" not in p.stderr
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("armctl simulate: error:"), p.stderr


def test_api_refuses_what_the_files_refuse():
    with pytest.raises(ValueError, match="known_fraction"):
        scenario.validate({"known_fraction": 0})
    with pytest.raises(ValueError, match="runs"):
        S.Study(mode="random", runs=1e20)
    with pytest.raises(ValueError, match="parameters.n_nodes"):
        S.Study(parameters={"n_nodes": 7.9})
    assert armctl.SimulationResult is not None


def test_python_m_armctl_sweep_has_the_same_error_handling(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert S.main(["--controllers", "pd", "--out", str(blocker / "sub")]) == 1
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("armctl sweep: error:"), lines
    assert S.main(["--workers", "-1", "--out", str(tmp_path / "o")]) == 2
    assert not (tmp_path / "o").exists()
