"""armctl.simulate(..., hardened=True) and `armctl simulate --hardened`: the 1 kHz-safe FV preset
of docs/REALTIME.md through the implementation-neutral front end."""

from __future__ import annotations

import json

import armctl
import numpy as np
import pytest
from armctl import cli


def test_hardened_core_matches_reference():
    # 3 s at 1 kHz: the hardened loop does not chatter, so the two implementations stay together.
    a = armctl.simulate("fv", hardened=True, duration=3.0)
    b = armctl.simulate("fv", hardened=True, duration=3.0, implementation="reference")
    assert a.ok and b.ok
    assert np.max(np.abs(a.q - b.q)) <= 1e-9
    np.testing.assert_allclose(a.internals["a_hat"], b.internals["a_hat"], rtol=1e-9, atol=1e-12)


def test_hardened_at_1khz_beats_the_paper_design_and_backstepping():
    hard = armctl.simulate("fv", hardened=True, duration=20.0)
    paper = armctl.simulate("fv", duration=20.0)
    bs = armctl.simulate("backstepping", duration=20.0)
    late = hard.t >= 10.0
    e_hard = np.abs(hard.error[late]).max(axis=0)
    assert np.all(e_hard <= np.abs(bs.error[late]).max(axis=0))
    assert np.all(e_hard <= np.abs(paper.error[late]).max(axis=0))
    assert np.abs(hard.tau[hard.t >= 1.0]).max() <= 50.0
    assert hard.internals["a_hat"].max() <= 10.0 and hard.internals["theta_hat"].max() <= 10.0
    # within 1.5x of what the run measures today (0.00037, 0.00012 rad; 28.4 N m; â 0.690,
    # θ̂ 0.667 at most)
    assert np.all(e_hard <= [0.00056, 0.00018]) and np.all(e_hard >= [0.00025, 0.00008])
    assert 19.0 <= np.abs(hard.tau[hard.t >= 1.0]).max() <= 42.6
    assert 0.46 <= hard.internals["a_hat"].max() <= 1.04
    assert 0.44 <= hard.internals["theta_hat"].max() <= 1.0
    assert hard.config["hardened"] is True


def test_hardened_only_for_fv():
    with pytest.raises(ValueError, match="hardened"):
        armctl.simulate("backstepping", hardened=True, duration=0.1)


def test_cli_hardened(tmp_path, capsys):
    out = tmp_path / "run"
    rc = cli.main(["simulate", "--controller", "fv", "--hardened", "--duration", "2",
                   "--no-figures", "--out", str(out)])
    assert rc == 0
    summary = json.loads((out / "summary.json").read_text())
    text = json.dumps(summary)
    assert "hardened" in text
    rc = cli.main(["simulate", "--controller", "pd", "--hardened", "--duration", "1",
                   "--no-figures", "--out", str(tmp_path / "bad")])
    assert rc != 0
    assert "hardened" in capsys.readouterr().err
