"""Start-up stays light: the heavy libraries are imported where they are used, not with the
package or the command line (behaviour, read from ``sys.modules`` of a fresh interpreter; the
time this saves is measured in bench/bench_paper.py, never asserted).

matplotlib is imported when the first figure is drawn, pandas when a table is built, SciPy
where a metric needs it; ``import armctl``, ``import armctl.cli``, ``armctl --help`` and the
modules the paper pipeline imports before its first figure (:mod:`armctl.paper`,
:mod:`armctl.plots`, :mod:`armctl.metrics`, :mod:`armctl.longrun`, :mod:`armctl.report`) import
none of them.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("matplotlib", "pandas", "scipy", "pyarrow", "PIL")


def _loaded_after(code: str) -> set[str]:
    """The top-level packages of HEAVY that a fresh interpreter holds after running ``code``."""
    probe = (f"{code}\nimport json, sys\n"
             f"print(json.dumps(sorted(m for m in {list(HEAVY)!r} if m in sys.modules)))")
    p = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    return set(json.loads(p.stdout.strip().splitlines()[-1]))


@pytest.mark.parametrize("code", [
    "import armctl",
    "import armctl.cli",
    "import armctl.paper, armctl.plots, armctl.metrics, armctl.longrun, armctl.report, "
    "armctl.report_long, armctl.output",
    # --help builds every subcommand's parser (the extra commands' modules too)
    "import armctl.cli, contextlib, io\n"
    "with contextlib.redirect_stdout(io.StringIO()):\n"
    "    assert armctl.cli.main(['--help']) == 0\n"
    "    assert armctl.cli.main(['paper', '--help']) == 0",
])
def test_start_up_imports_no_heavy_library(code):
    assert _loaded_after(code) == set()


def test_drawing_a_figure_imports_matplotlib():
    """The other side of the lazy import: the probe above can see matplotlib when it is
    there (a figure drawn through armctl.plots imports it, and no earlier import did)."""
    code = ("import sys, numpy as np\n"
            "from armctl import plots\n"
            "assert 'matplotlib' not in sys.modules\n"
            "fig, axes = plots._new()\n"
            "plots._plot(axes[0, 0], np.linspace(0, 1, 50), np.linspace(0, 1, 50))")
    assert "matplotlib" in _loaded_after(code)
