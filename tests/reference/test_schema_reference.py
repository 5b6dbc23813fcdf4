"""Bad input for every field of every params class of the reference, generated from the
reference's own field table (armctl.reference.fields).

For each field (nested groups expanded: ``safety.tau_max``, ``observer.bandwidth``,
``nominal.m1``) the cases follow from its kind and rule: NaN, +-inf (unless the field accepts
them), out of range (below a numeric or sibling lower bound, above an upper bound), wrong type
and wrong shape.  Each case is tried at construction (keyword on the class that owns the
field) and by assignment on a default object through its dotted path: both must raise the
expected exception with a message starting with the field's dotted path, and the assignment
must leave every field of the object exactly as it was.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
from armctl.reference import fields as fl
from conftest import ref

NAN, INF = math.nan, math.inf

#: Every params/settings class of the reference (controllers' params include the baselines).
OWNERS = (ref.FVParams, ref.BacksteppingParams, ref.PDParams, ref.ComputedTorqueParams,
          ref.ArmParams, ref.DisturbanceParams, ref.SinusoidReference, ref.SafetyParams,
          ref.DisturbanceObserverParams, ref.SimSettings)


def _bad_numbers(spec: fl.Spec, current, obj, path: str):
    """(label, value, exception, {sibling path: value set first}) for a scalar or the first
    entry of an array; ``current`` is the field's default value."""
    kind = spec.kind
    array = kind in ("vector", "matrix")

    def put(x):
        if not array:
            return x
        a = np.array(current, dtype=float)
        a.flat[0] = x
        return a

    cases = [] if kind == "int" else [("nan", put(NAN), ValueError, {})]
    if not spec.allow_inf and kind != "int":
        cases += [("+inf", put(INF), ValueError, {}), ("-inf", put(-INF), ValueError, {})]
    head = path.rpartition(".")[0]
    for bound, lower in ((spec.min, True), (spec.max, False)):
        if bound is None:
            continue
        inclusive = spec.min_inclusive if lower else spec.max_inclusive
        side = "below" if lower else "above"
        if isinstance(bound, str):  # a sibling bound: give the sibling a finite value first
            sibling = f"{head}.{bound}" if head else bound
            shape = np.shape(fl.get_path(obj, sibling))
            sib = np.full(shape, 1.0) if shape else 1.0
            cases.append((f"{side}-{bound}", put(0.5 if lower else 1.5), ValueError,
                          {sibling: sib}))
            if spec.allow_inf:  # an interval that accepts nothing
                cases.append((f"empty-{bound}", put(-INF if lower else INF), ValueError, {}))
            continue
        if abs(bound) == INF:
            if not inclusive:  # e.g. a lower end of +inf
                cases.append((f"{side}-{bound:g}", put(bound), ValueError, {}))
            continue
        step = 1 if kind == "int" else 0.5
        value = bound if not inclusive else (bound - step if lower else bound + step)
        cases.append((f"{side}-{bound:g}", put(value), ValueError, {}))
    if array:
        cases += [("wrong-shape", np.zeros(np.size(current) + 1), ValueError, {}),
                  ("str-dtype", np.full(np.shape(current), "a"), TypeError, {}),
                  ("complex", np.zeros(np.shape(current), dtype=complex), TypeError, {})]
    else:
        cases += [("str", "1.0", TypeError, {}), ("bool", True, TypeError, {}),
                  ("complex", 1j, TypeError, {})]
        if kind == "int":
            cases.append(("float", 1.5, TypeError, {}))
        else:
            cases.append(("array", np.zeros(2), TypeError, {}))
    return cases


def _bad_per_joint(spec: fl.Spec, current, obj, path: str):
    """A per-joint gain: the scalar's bad cases (a real sets every joint), each bad value also
    on the last joint of an otherwise valid array of n, a wrong length and a wrong dtype."""
    n = spec.shape(obj)[0]
    first = float(np.ravel(current)[0])
    scalar = [c for c in _bad_numbers(dataclasses.replace(spec, kind="real"), first, obj, path)
              if c[0] != "array"]
    per = []
    for label, value, exc, setup in scalar:
        if isinstance(value, float):
            a = np.full(n, first)
            a[-1] = value
            per.append((f"joint-{label}", a, exc, setup))
    return scalar + per + [("wrong-shape", np.ones(n + 1), ValueError, {}),
                           ("str-dtype", np.full(n, "a"), TypeError, {})]


def bad_cases(spec: fl.Spec, current, obj, path: str):
    if spec.kind == "per_joint":
        return _bad_per_joint(spec, current, obj, path)
    if spec.kind in ("real", "int", "vector", "matrix"):
        return _bad_numbers(spec, current, obj, path)
    if spec.kind == "bool":
        return [("str", "yes", TypeError, {}), ("int", 1, TypeError, {})]
    if spec.kind == "enum":
        return [("unknown", "bogus", ValueError, {}), ("int", 1, TypeError, {})]
    assert spec.kind == "group", spec.kind  # the network
    cases = [("str", "network", TypeError, {}), ("none", None, TypeError, {})]
    if spec.extra is not None:
        n_in = 4 if current.n_inputs == 8 else 8
        cases.append(("wrong-inputs", ref.RbfNetwork.default(n_in, 7), ValueError, {}))
    return cases


def _cases():
    out = []
    for owner in OWNERS:
        obj = owner()
        for path, spec in fl.flat(owner):
            for label, value, exc, setup in bad_cases(spec, fl.get_path(obj, path), obj, path):
                out.append(pytest.param(owner, path, value, exc, setup,
                                        id=f"{owner.__name__}.{path}-{label}"))
    return out


CASES = _cases()


def snapshot(obj) -> dict:
    """Every leaf value of ``obj`` (copies), by dotted path."""
    out = {}
    for path, _ in fl.flat(type(obj)):
        v = fl.get_path(obj, path)
        out[path] = v if isinstance(v, ref.RbfNetwork) else np.array(v, copy=True)
    return out


def assert_same(before: dict, after: dict) -> None:
    assert before.keys() == after.keys()
    for k, v in before.items():
        if isinstance(v, ref.RbfNetwork):
            assert after[k] is v, k
        else:
            assert np.asarray(after[k]).tobytes() == v.tobytes(), k


def _starts_with(path: str) -> str:
    return "^" + re.escape(path) + r"(\[\d+\])?: "  # a per-joint gain names its entry


@pytest.mark.parametrize("owner, path, value, exc, setup", CASES)
def test_bad_value_rejected_naming_the_field_and_nothing_changes(owner, path, value, exc, setup):
    # construction: the class that owns the field, by keyword, the sibling set at once
    head, _, leaf = path.rpartition(".")
    cls = type(fl.get_path(owner(), head)) if head else owner
    kwargs = {s.rpartition(".")[2]: v for s, v in setup.items()}
    with pytest.raises(exc, match=_starts_with(f"{cls.__name__}.{leaf}")):
        cls(**kwargs, **{leaf: value})
    # assignment through the dotted path on a default object (the sibling changed first)
    obj = owner()
    for sib, sib_value in setup.items():
        fl.set_path(obj, sib, sib_value)
    before = snapshot(obj)
    if owner.__dataclass_params__.frozen and not head:
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(obj, path, value)
    else:
        with pytest.raises(exc, match=_starts_with(f"{owner.__name__}.{path}")):
            fl.set_path(obj, path, value)
    assert_same(before, snapshot(obj))


def test_every_field_of_every_controller_has_cases():
    ids = {p.id.rsplit("-", 1)[0] for p in CASES}
    for owner in OWNERS:
        for path, _ in fl.flat(owner):
            assert any(i.startswith(f"{owner.__name__}.{path}") for i in ids), path
    # the nested groups are expanded: one example each
    assert "FVParams.safety.tau_max" in ids and "BacksteppingParams.observer.d_max" in ids
    assert "PDParams.nominal.m1" in ids and "ComputedTorqueParams.safety.t_max" in ids


def test_valid_values_accepted_and_keyword_order_does_not_matter():
    # SimSettings(dt=100, duration=1000) and SimSettings(duration=1000, dt=100): one object
    a = ref.SimSettings(dt=100.0, duration=1000.0)
    b = ref.SimSettings(duration=1000.0, dt=100.0)
    assert (a.dt, a.duration) == (b.dt, b.duration) == (100.0, 1000.0)
    p = ref.FVParams(a_max=10.0, a_min=0.0)
    assert (p.a_min, p.a_max) == (0.0, 10.0)
    fl.set_path(p, "safety.tau_max", [5.0, INF])  # inf allowed: no limit on joint 2
    assert p.safety.tau_max.tolist() == [5.0, INF]
    fl.set_path(p, "nominal.m1", 1.5)  # a frozen group is replaced by a valid copy
    assert p.nominal.m1 == 1.5


def test_a_stale_hardened_cap_is_refused_naming_robust_gain_max():
    p = ref.FVParams.hardened(1e-3)
    before = snapshot(p)
    with pytest.raises(ValueError, match=_starts_with("FVParams.robust_gain_max")):
        p.robust_gain_max = p.robust_gain_max * 2
    with pytest.raises(ValueError, match=_starts_with("FVParams.r1")):
        fl.set_path(p, "r1", -1.0)
    assert_same(before, snapshot(p))
    p.robust_gain_max = p.robust_gain_max / 2  # below the cap: accepted
