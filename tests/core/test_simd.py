"""The RBF layer's exp kernels chosen at run time (cpp/include/armctl/simd_exp.hpp): each path,
forced through the environment variable ARMCTL_SIMD in a fresh interpreter, agrees with the
NumPy reference (armctl.reference) to 1e-13 relative, and the two paths give the same bits for
the networks and for whole controller steps (so the n = 2 runs cannot depend on the CPU)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]

# Run in a child interpreter (the kernel is chosen once per process, on first use).
CHILD = r"""
import json, sys
import numpy as np
import armctl_core as core
import armctl.reference as ref

out = {"path": core.simd_path(), "rbf": {}, "steps": {}}
for n, inputs, general in [(7, 8, False), (7, 4, False), (7, 4, True), (16, 8, True),
                           (64, 8, False), (128, 4, False)]:
    centres = ref.default_centres(inputs, n)
    if general:
        centres = centres + 0.01 * np.arange(1, inputs + 1)[:, None]
    net_c = core.RbfNetwork_[(n, inputs)](centres=centres)
    net_r = ref.RbfNetwork(centres, np.full(n, 2.0))
    rng = np.random.default_rng(n + inputs)
    xs = list(rng.uniform(-3, 3, (60, inputs))) + [np.full(inputs, 60.0), np.full(inputs, 1e3),
                                                   np.full(inputs, 0.0)]
    worst, got = 0.0, []
    for x in xs:
        s_c, s_r = np.asarray(net_c.evaluate(x)), net_r.evaluate(x)
        rel = np.abs(s_c - s_r) / np.where(s_r == 0, 1.0, np.abs(s_r))
        worst = max(worst, float(rel.max()))
        got.append(s_c.tobytes().hex())
    out["rbf"][f"{n}_{inputs}_{general}"] = {"worst_rel": worst, "bits": got}
d = core.bench_inputs(200)
for kind in ("backstepping", "fv"):
    c = core.BacksteppingController() if kind == "backstepping" else core.FVController()
    taus = []
    for k in range(200):
        tau = c.step(float(d["t"][k]), d["q"][k], d["qd"][k],
                     (d["xd"][k], d["xd_dot"][k], d["xd_ddot"][k]), 1e-3)
        taus.append(np.asarray(tau).tobytes().hex())
    out["steps"][kind] = taus
json.dump(out, sys.stdout)
"""


def _cpu_has_avx2() -> bool:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return False
    return any(line.startswith("flags") and " avx2" in line for line in text.splitlines())


def _run(simd: str) -> dict:
    env = dict(os.environ, ARMCTL_SIMD=simd)
    proc = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True, env=env,
                          cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


@pytest.fixture(scope="module")
def runs() -> dict:
    return {simd: _run(simd) for simd in ("sse2", "avx2", "auto")}


def test_the_forced_path_is_the_one_taken(runs):
    want_avx2 = "avx2" if _cpu_has_avx2() else "sse2"  # asked-for AVX2 needs the CPU's AVX2
    assert runs["sse2"]["path"] == "sse2"
    assert runs["avx2"]["path"] == want_avx2
    assert runs["auto"]["path"] == want_avx2


@pytest.mark.parametrize("simd", ["sse2", "avx2"])
def test_each_path_matches_the_numpy_reference(runs, simd):
    for key, r in runs[simd]["rbf"].items():
        # exp(a) inherits the rounding of a = -|x - c|^2/(2b^2) (|a| up to ~30): 1e-13 relative.
        assert r["worst_rel"] <= 1e-13, f"{simd} {key}: {r['worst_rel']:.3g}"


def test_paths_give_the_same_bits(runs):
    a, b = runs["sse2"], runs["avx2"]
    for key in a["rbf"]:
        assert a["rbf"][key]["bits"] == b["rbf"][key]["bits"], f"network {key} differs"
    for kind in a["steps"]:
        assert a["steps"][kind] == b["steps"][kind], f"{kind} torques differ between paths"


def test_the_comparison_sees_a_one_ulp_change(runs):
    """Not vacuous: one ulp in one Gaussian changes the hex the test compares."""
    h = runs["sse2"]["rbf"]["7_4_False"]["bits"][0]
    s = np.frombuffer(bytes.fromhex(h), dtype=np.float64).copy()
    s[3] = np.nextafter(s[3], np.inf)
    assert s.tobytes().hex() != h
