"""C++ embedding (docs/REALTIME.md, "Embedding"): install the header-only library into a
temporary prefix, build examples/ against the installed package with
find_package(armctl CONFIG REQUIRED), run the 1 kHz loop for 2 s and check what it prints."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.skipif(
    shutil.which("cmake") is None or shutil.which("ninja") is None,
    reason="needs cmake and ninja",
)


def _run(cmd, **kw):
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    assert proc.returncode == 0, f"{cmd} failed:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("embed")
    build, prefix = tmp / "build", tmp / "prefix"
    _run(["cmake", "-S", ROOT, "-B", build, "-G", "Ninja", "-DARMCTL_BUILD_PYTHON=OFF",
          "-DARMCTL_BUILD_TESTS=OFF", "-DARMCTL_BUILD_BENCH=OFF"])
    _run(["cmake", "--install", build, "--prefix", prefix])
    return tmp, prefix


def test_install_exports_the_target(installed):
    _, prefix = installed
    assert (prefix / "include" / "armctl" / "armctl.hpp").is_file()
    assert (prefix / "include" / "armctl" / "safety.hpp").is_file()
    configs = list(prefix.glob("lib*/**/cmake/armctl/armctlConfig.cmake")) + list(
        prefix.glob("lib*/cmake/armctl/armctlConfig.cmake"))
    assert configs, "armctlConfig.cmake not installed"
    targets = configs[0].parent / "armctlTargets.cmake"
    assert "armctl::armctl" in targets.read_text()


def test_example_builds_against_the_install_and_runs(installed):
    tmp, prefix = installed
    build = tmp / "examples"
    _run(["cmake", "-S", ROOT / "examples", "-B", build, "-G", "Ninja",
          f"-DCMAKE_PREFIX_PATH={prefix}"])
    _run(["cmake", "--build", build, "-j", "2"])
    out = _run([build / "rt_loop", "--seconds", "2"], timeout=120)
    # Real-time setup is reported either way (permitted or not), and the loop carries on.
    assert re.search(r"^mlockall: (ok|not permitted)", out, re.M), out
    assert re.search(r"^SCHED_FIFO: (ok|not permitted)", out, re.M), out
    assert "2000 periods" in out
    for label in ("period jitter", "step time"):
        m = re.search(label + r".*p50 ([\d.]+) p99 ([\d.]+) p99\.9 ([\d.]+) max ([\d.]+)", out)
        assert m, out
        p50, p99, p999, mx = map(float, m.groups())
        assert 0.0 <= p50 <= p99 <= p999 <= mx  # ordered quantiles, not wall-clock limits
    m = re.search(r"max \|e\| over the second half \(rad\): ([\d.]+) ([\d.]+)", out)
    assert m, out
    # the hardened FV tracks at 1 kHz (the plant is simulated in the loop, so the numbers do not
    # depend on timing): within 1.5x of today's 0.00115, 0.00039 rad, both sides
    e1, e2 = map(float, m.groups())
    assert 0.00077 <= e1 <= 0.0017 and 0.00026 <= e2 <= 0.00059, out
    assert "failed steps: 0" in out
    assert out.rstrip().endswith("result: ok")
