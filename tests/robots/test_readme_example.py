"""The README's 7-joint Python example runs as printed: the block under "Any robot" is
executed as it stands, and what the README says of it (status ok, max |e| over the last
second within 0.1 rad on every joint, torques below 50 N m) holds."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[2] / "README.md"


def test_readme_seven_joint_example_runs():
    text = README.read_text(encoding="utf-8")
    section = text.split("## Any robot", 1)[1]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    assert len(block.strip().splitlines()) == 5  # the promise: five lines of Python
    scope: dict = {}
    exec(compile(block, "README.md (Any robot)", "exec"), scope)
    out = scope["out"]
    assert out["status"] == "ok"
    assert out["q"].shape == (5001, 7)
    err = np.abs(out["q"] - out["xd"])[-1000:].max(axis=0)
    assert np.all(err < 0.1), err
    assert err.max() > 1e-3  # the nominal model is 60 %: the error is not trivially zero
    assert np.abs(out["tau"]).max() < 50.0
