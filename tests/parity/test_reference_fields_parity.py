"""The reference's own field table equals the compiled core's ``__fields__``.

The NumPy reference keeps its own description of every parameter (armctl.reference.fields;
it never reads the core's).  For every params/settings class, nested groups included, the
two must agree on the field names (in order), kind, default, shape, bounds (a number or a
sibling's name, inclusive or not), whether +-inf is accepted and the enum choices: a field
added, renamed, re-defaulted or re-ranged on one side only fails here.
"""

from __future__ import annotations

import dataclasses
import math

import armctl_core as core
import numpy as np
import pytest
from armctl.reference import fields as fl
from armctl.reference.rbf_network import network_table
from conftest import ref

#: The keys of every row (the agreed format of ``__fields__``).
KEYS = {"name", "kind", "type", "default", "shape", "unit", "rule", "min", "max",
        "min_inclusive", "max_inclusive", "allow_inf", "choices", "doc", "equation",
        "settable"}
#: What must be equal on both sides.
COMPARED = ("kind", "shape", "min", "max", "min_inclusive", "max_inclusive", "allow_inf",
            "choices")

N = 7  # the node count of the defaults


def _core_classes():
    return {
        "ArmParams": core.ArmParams, "DisturbanceParams": core.DisturbanceParams,
        "SinusoidReference": core.SinusoidReference, "SafetyParams": core.SafetyParams,
        "DisturbanceObserverParams": core.DisturbanceObserverParams,
        "FVParams": core.FVParams_[N], "BacksteppingParams": core.BacksteppingParams_[N],
        "PDParams": core.PDParams, "ComputedTorqueParams": core.ComputedTorqueParams,
        "SimSettings": core.SimSettings,
    }


REF_CLASSES = (ref.ArmParams, ref.DisturbanceParams, ref.SinusoidReference, ref.SafetyParams,
               ref.DisturbanceObserverParams, ref.FVParams, ref.BacksteppingParams,
               ref.PDParams, ref.ComputedTorqueParams, ref.SimSettings)


def _same_value(a, b) -> bool:
    if isinstance(a, str) or isinstance(b, str) or a is None or b is None:
        return a == b
    if isinstance(a, bool) or isinstance(b, bool):
        return a == b
    if isinstance(a, (list, tuple)) and any(isinstance(x, str) for x in a):
        return list(a) == list(b)  # enum choices
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return x.shape == y.shape and bool(np.all((x == y) | (np.isnan(x) & np.isnan(y))))


def _normal(key, value):
    if key == "shape" and value is not None:
        return tuple(value)
    if key == "choices" and value is not None:
        return list(value)
    if key in ("min", "max") and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    return value


def _compare(path: str, ref_rows, core_rows, core_group_cls, errors: list) -> None:
    names_r = [r["name"] for r in ref_rows]
    names_c = [r["name"] for r in core_rows]
    if names_r != names_c:
        errors.append(f"{path}: names differ: reference {names_r}, core {names_c}")
        return
    for r, c in zip(ref_rows, core_rows):
        where = f"{path}.{r['name']}"
        for key in COMPARED:
            bound = {"min_inclusive": "min", "max_inclusive": "max"}.get(key)
            if bound is not None and r[bound] is None and c[bound] is None:
                continue  # no bound: whether it is inclusive means nothing
            a, b = _normal(key, r[key]), _normal(key, c[key])
            if not _same_value(a, b):
                errors.append(f"{where}: {key} reference {a!r} != core {b!r}")
        if not _same_value(r["default"], c["default"]):
            errors.append(f"{where}: default reference {r['default']!r} != core "
                          f"{c['default']!r}")
        if r["kind"] == "group":
            nested = core_group_cls(c["type"])
            if nested is None:
                errors.append(f"{where}: the core names group type {c['type']!r}, not bound")
                continue
            ref_default = getattr(r["_cls"](), r["name"])
            if isinstance(ref_default, ref.RbfNetwork) and not hasattr(nested, "__fields__"):
                # the bound network describes itself by its centres/widths: the defaults
                for row in network_table(ref_default):
                    value = getattr(nested(), row["name"])
                    if not _same_value(row["default"], value.tolist()):
                        errors.append(f"{where}.{row['name']}: default differs")
            elif isinstance(ref_default, ref.RbfNetwork):
                _compare(where, network_table(ref_default), nested.__fields__, core_group_cls,
                         errors)
            else:
                _compare(where, _rows(type(ref_default)), nested.__fields__, core_group_cls,
                         errors)


def _rows(cls):
    return [dict(row, _cls=cls) for row in fl.table(cls)]


def _core_group(type_name: str):
    """The bound class a group row names (the networks are in ``core.RbfNetwork_``)."""
    cls = getattr(core, type_name, None)
    if cls is None:
        cls = next((c for c in core.RbfNetwork_.values() if c.__name__ == type_name), None)
    return cls


@pytest.mark.parametrize("ref_cls", REF_CLASSES, ids=lambda c: c.__name__)
def test_reference_table_equals_core_fields(ref_cls):
    core_cls = _core_classes()[ref_cls.__name__]
    assert hasattr(core_cls, "__fields__"), f"{core_cls.__name__} has no __fields__"
    errors: list = []
    _compare(ref_cls.__name__, _rows(ref_cls), core_cls.__fields__, _core_group, errors)
    assert not errors, "\n".join(errors)


# ---- the reference's table on its own (independent of the core) -----------------------------


@pytest.mark.parametrize("ref_cls", REF_CLASSES, ids=lambda c: c.__name__)
def test_reference_table_is_complete_and_in_the_agreed_format(ref_cls):
    rows = fl.table(ref_cls)
    assert [r["name"] for r in rows] == [f.name for f in dataclasses.fields(ref_cls)]
    for r in rows:
        assert set(r) == KEYS, r["name"]
        assert r["kind"] in ("real", "int", "bool", "enum", "vector", "matrix", "group",
                             "per_joint")
        assert isinstance(r["doc"], str) and r["doc"], r["name"]
        assert (r["shape"] is not None) == (r["kind"] in ("vector", "matrix", "per_joint")), \
            r["name"]
        assert (r["choices"] is not None) == (r["kind"] == "enum"), r["name"]
        if r["kind"] == "enum":
            assert r["default"] in r["choices"]
        for b in (r["min"], r["max"]):  # a sibling bound names a field of the same class
            assert b is None or isinstance(b, (int, float)) or b in [x["name"] for x in rows]


def test_defaults_of_the_table_are_the_paper_values():
    by = {r["name"]: r for r in fl.table(ref.FVParams)}
    # r1 per joint: the paper's 10 on both joints
    assert by["r1"]["default"] == [10.0, 10.0] and by["beta"]["default"] == 10.0  # sec. 4.2
    assert by["o_rate"]["default"] == 0.2 and by["a_hat0"]["default"] == 0.5
    assert by["adaptive_law"]["default"] == "consistent"
    bs = {r["name"]: r for r in fl.table(ref.BacksteppingParams)}
    assert (bs["r1"]["default"], bs["kappa"]["default"], bs["sigma1"]["default"]) == (
        [10.0, 10.0], 0.3, 0.002)  # sec. 4.1
    assert np.array_equal(bs["W_hat0"]["default"], np.zeros((N, 2)))
    arm = {r["name"]: r["default"] for r in fl.table(ref.ArmParams)}
    assert (arm["m1"], arm["m2"], arm["l1"], arm["g"]) == (2.0, 0.85, 0.35, 9.8)  # Table 1
    tau = {r["name"]: r for r in fl.table(ref.SafetyParams)}["tau_max"]
    assert tau["default"] == [math.inf, math.inf] and tau["allow_inf"]


def test_the_error_message_states_the_rule_of_the_table():
    rule = {r["name"]: r["rule"] for r in fl.table(ref.FVParams)}["o0"]
    with pytest.raises(ValueError) as err:
        ref.FVParams(o0=-1.0)
    assert str(err.value) == f"FVParams.o0: must be {rule} (got -1.0)"
