"""Per-joint gains through the front end (docs/DESIGN.md, "Per-joint gains"): the binding's
property, ``armctl.simulate(gains=...)``, ``--set`` text and the schema's checks accept a real
(every joint) or one value per joint; a wrong length, NaN or a value <= 0 is one ValueError
naming the field (and the entry), the object unchanged."""

from __future__ import annotations

import copy
import pickle

import armctl
import armctl_core as core  # required: never skipped (conftest.py)
import numpy as np
import pytest
from armctl import schema
from armctl.simulation import group_fields


def test_property_reads_an_array_and_takes_a_real_or_n_values():
    p = core.FVParams()
    assert p.r1.dtype == np.float64 and p.r1.shape == (2,)
    p.r1 = 5.0
    assert np.array_equal(p.r1, [5.0, 5.0])
    p.r1 = [3.0, 7.0]
    assert np.array_equal(p.r1, [3.0, 7.0])
    for bad, match in (([1.0, 2.0, 3.0], r"^FVParams_N7\.r1: expected shape \(2,\)"),
                       ([1.0, float("nan")], r"^FVParams_N7\.r1\[1\]: must be finite and > 0"),
                       ([0.0, 1.0], r"^FVParams_N7\.r1\[0\]: must be finite and > 0"),
                       (-1.0, r"^FVParams_N7\.r1: must be finite and > 0")):
        with pytest.raises(ValueError, match=match):
            p.r1 = bad
        assert np.array_equal(p.r1, [3.0, 7.0])  # unchanged
    entry = {f["name"]: f for f in core.FVParams.__fields__}["r1"]
    assert entry["kind"] == "per_joint" and entry["shape"] == (2,)
    assert entry["default"] == [10.0, 10.0]
    assert "r1=[3.0, 7.0]" in repr(p)
    for q in (pickle.loads(pickle.dumps(p)), copy.copy(p), copy.deepcopy(p)):
        assert np.array_equal(q.r1, [3.0, 7.0])
    b = core.BacksteppingParams(r1=[2.0, 4.0], r2=6.0)
    assert np.array_equal(b.r1, [2.0, 4.0]) and np.array_equal(b.r2, [6.0, 6.0])
    pd = core.PDParams(kp=[50, 80], kd=0)
    assert np.array_equal(pd.kp, [50.0, 80.0]) and np.array_equal(pd.kd, [0.0, 0.0])


def test_schema_and_set_text_accept_both_forms():
    f = group_fields("gains", "fv")["r1"]
    assert f.kind == "per_joint" and f.numeric and f.default == 10.0
    assert schema.check(f, 5) == 5.0
    assert schema.check(f, [1, 2]) == [1.0, 2.0]
    assert schema.parse_text(f, "5") == 5.0
    assert schema.parse_text(f, "[20,10]") == [20.0, 10.0]
    assert schema.parse_text(f, "20,10") == [20.0, 10.0]
    with pytest.raises(ValueError, match=r"^gains\.r1: expected shape \(2,\)"):
        schema.parse_text(f, "[1,2,3]", name="gains.r1")
    with pytest.raises(TypeError, match=r"^gains\.r1: expected a number"):
        schema.check(f, "x", name="gains.r1")


@pytest.mark.parametrize("implementation", ["core", "reference"])
def test_simulate_with_per_joint_gains(implementation):
    kw = dict(dt=1e-3, duration=0.2, implementation=implementation)
    base = armctl.simulate("pd", gains={"kp": 100.0}, **kw)
    same = armctl.simulate("pd", gains={"kp": [100.0, 100.0]}, **kw)
    assert np.array_equal(base.tau, same.tau)  # equal entries: the scalar, bit for bit
    other = armctl.simulate("pd", gains={"kp": [300.0, 100.0]}, **kw)
    assert other.ok and not np.array_equal(other.tau[1:, 0], base.tau[1:, 0])
    with pytest.raises(ValueError, match=r"kp"):
        armctl.simulate("pd", gains={"kp": [1.0, 2.0, 3.0]}, **kw)
