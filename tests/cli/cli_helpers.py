"""What the command-line tests share: ``armctl`` run as a user runs it (a subprocess, so the
tests see its real stderr and exit code), and the check of a refused scenario file. Loaded by
``conftest.load_test_module("cli/cli_helpers.py", ...)`` (tests/ is not a package)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


def run_cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """``python -m armctl.cli ARGS`` with this interpreter and its import path."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    return subprocess.run([sys.executable, "-m", "armctl.cli", *args], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=600)


def scenario_refusal(tmp_path: Path, text: str) -> tuple[subprocess.CompletedProcess, str]:
    """Runs ``armctl simulate --scenario FILE`` on a TOML file holding ``text`` and checks
    the refusal every bad file gets: a non-zero exit, no traceback, exactly one line on stderr
    naming the file, and no output folder written. Returns the process and that line."""
    path = tmp_path / "bad.toml"
    path.write_text(text)
    p = run_cli("simulate", "--scenario", str(path), "--out", str(tmp_path / "o"))
    assert p.returncode != 0, p.stdout
    assert "Traceback" not in p.stderr
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and str(path) in lines[0], p.stderr
    assert not (tmp_path / "o").exists()  # nothing written before the scenario is checked
    return p, lines[0]
