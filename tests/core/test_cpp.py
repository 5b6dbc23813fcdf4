"""Runs the C++ test suite (CTest: cpp/tests) from pytest, so the single test command covers it.

Configures the header-only core with ARMCTL_BUILD_TESTS=ON (no Python module) in a temporary
build dir, builds it (at most 2 parallel jobs) and runs ``ctest --output-on-failure``. Skipped
only when cmake itself is missing; a missing compiler, Eigen or doctest is a failure.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _run(cmd, **kw):
    proc = subprocess.run(cmd, capture_output=True, text=True, **kw)
    assert proc.returncode == 0, (
        f"{' '.join(map(str, cmd))} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    )
    return proc


@pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake is not installed")
def test_ctest_suite(tmp_path):
    build = tmp_path / "build"
    generator = ["-G", "Ninja"] if shutil.which("ninja") else []
    _run(["cmake", "-S", str(ROOT), "-B", str(build), *generator,
          "-DCMAKE_BUILD_TYPE=Release", "-DARMCTL_BUILD_PYTHON=OFF",
          "-DARMCTL_BUILD_TESTS=ON", "-DARMCTL_BUILD_BENCH=OFF",
          # test_pinocchio: Pinocchio from this interpreter's pin wheel, always (never dropped)
          f"-DPython_EXECUTABLE={sys.executable}", "-DARMCTL_REQUIRE_PINOCCHIO=ON"])
    _run(["cmake", "--build", str(build), "--parallel", "2"])
    env = dict(os.environ, CTEST_OUTPUT_ON_FAILURE="1")
    proc = _run(["ctest", "--test-dir", str(build), "--output-on-failure"], env=env)
    print(proc.stdout)
    # the core's own suite must have been among what ran (not an empty CTest run)
    assert "test_core" in proc.stdout and "100% tests passed" in proc.stdout, proc.stdout
    assert "test_pinocchio" in proc.stdout, proc.stdout
