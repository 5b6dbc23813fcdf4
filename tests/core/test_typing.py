"""The installed armctl_core ships PEP 561 stubs, and a README-style script type-checks."""

from __future__ import annotations

import importlib.util
import pathlib
import subprocess
import sys
import textwrap

import pytest


def _stub_dir() -> pathlib.Path:
    spec = importlib.util.find_spec("armctl_core")
    return pathlib.Path(spec.origin).parent / "armctl_core-stubs"


def test_stubs_installed_with_typed_signatures():
    d = _stub_dir()
    assert (d / "__init__.pyi").is_file() and (d / "py.typed").is_file()
    text = (d / "__init__.pyi").read_text()
    assert "def simulate(" in text and "memory_budget" in text
    assert "class FVController_N7" in text
    assert "def step(self, t: typing.Any" not in text
    assert "dt: float" in text and "substeps: int" in text  # keyword constructors typed


def test_mypy_accepts_a_readme_style_script(tmp_path):
    pytest.importorskip("mypy")
    script = tmp_path / "example.py"
    script.write_text(textwrap.dedent("""
        import numpy as np
        import armctl_core as core

        settings = core.SimSettings(dt=1e-3, duration=2.0)
        settings.q0 = [0.1, 0.2]  # setters typed: ArrayLike in, ndarray out
        settings.substeps = 3
        params = core.FVParams.hardened(1e-3)
        params.safety.tau_max = np.array([50.0, 50.0])
        ctrl = core.FVController(params)
        out = core.simulate(ctrl, settings=settings)
        tau = ctrl.step(0.0, np.zeros(2), np.zeros(2), core.SinusoidReference().sample(0.0), 1e-3)
        status, tau2 = ctrl.try_step(0.0, np.zeros(2), np.zeros(2),
                                     core.SinusoidReference().sample(0.0), 1e-3)
        name: str = core.status_name(core.Status.ok)
        print(out["status"], tau, status, tau2, name, ctrl.a_hat + 1.0)
    """))
    bad = tmp_path / "bad.py"
    bad.write_text("import armctl_core as core\ns = core.SimSettings()\ns.substeps = 'x'\n")
    run = [sys.executable, "-m", "mypy", "--no-incremental", "--ignore-missing-imports",
           "--cache-dir", str(tmp_path / "cache")]
    ok = subprocess.run(run + [str(script)], capture_output=True, text=True)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    # the stubs are really used: a type error in a bound call is caught
    ko = subprocess.run(run + [str(bad)], capture_output=True, text=True)
    assert ko.returncode != 0 and "bad.py" in ko.stdout, ko.stdout + ko.stderr
