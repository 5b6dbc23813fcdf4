"""The default gains of ``armctl.simulate`` come from the one field list beside each C++
params struct (``__fields__``), not from a second table in Python."""

from __future__ import annotations

import armctl_core  # noqa: F401  (required: never skipped, see conftest.py)
import pytest


def test_default_gains_are_the_papers_read_from_the_field_lists():
    """simulation.default_gains() is read from the params' __fields__; the values are the
    paper's (sec. 4.1: r1 = r2 = 10, l1 (kappa) = 0.3, sigma1 = 0.002, sigma2 = 0.1; sec. 4.2:
    r1 = beta1 = 10, o(t) = exp(-0.2 t)) and this project's baseline gains, written here
    independently of the field lists."""
    from armctl import simulation

    assert simulation.default_gains("backstepping") == {
        "r1": 10.0, "r2": 10.0, "kappa": 0.3, "sigma1": 0.002, "sigma2": 0.1}
    assert simulation.default_gains("fv") == {
        "r1": 10.0, "beta": 10.0, "o0": 1.0, "o_rate": 0.2, "adaptive_law": "consistent"}
    assert simulation.default_gains("pd") == {"kp": 100.0, "kd": 20.0}
    assert simulation.default_gains("computed_torque") == {"kp": 400.0, "kd": 40.0}
    assert simulation.default_gains("zero") == {}
    assert simulation.DEFAULT_GAINS == simulation.default_gains()
    assert set(simulation.DEFAULT_GAINS) == set(simulation.CONTROLLERS)
    # each is a field the gains= group accepts, at its schema default, and a copy
    for c, gains in simulation.DEFAULT_GAINS.items():
        fields = simulation.group_fields("gains", c)
        for name, value in gains.items():
            assert fields[name].default == value, (c, name)
    simulation.default_gains("fv")["r1"] = -1.0
    assert simulation.default_gains("fv")["r1"] == 10.0
    with pytest.raises(AttributeError):
        simulation.NO_SUCH_NAME  # noqa: B018
