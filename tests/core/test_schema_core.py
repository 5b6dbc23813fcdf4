"""Bad-input tests of the core's params/settings classes, generated from their ``__fields__``.

For every field of every bound params/settings class (the controllers' params, baselines
included, and the shared structs), set on a default object and on the live view a controller
exposes: NaN, +inf where ``allow_inf`` is false, a value just outside ``min``/``max`` (sibling
bounds included), a value of the wrong type and an array of the wrong shape. Each must raise
(ValueError, or TypeError for a wrong type) with a message that starts with the dotted path of
the field from the object it was set on, and leave the object exactly as it was (its pickled
state compared before and after). The accepted values the rule states are checked to be
accepted, so a rule that refuses too much fails here as well.

The format of ``__fields__`` itself is checked against the agreed keys, and every default it
states against the default-constructed attribute.
"""

from __future__ import annotations

import math
import pickle

import armctl_core as core
import numpy as np
import pytest

KEYS = {
    "name", "kind", "type", "default", "shape", "unit", "rule", "min", "max", "min_inclusive",
    "max_inclusive", "allow_inf", "choices", "doc", "equation", "settable",
}
KINDS = {"real", "int", "bool", "enum", "vector", "matrix", "group", "per_joint"}
NS = sorted({3, 7} & set(core.NODE_COUNTS))


def _classes():
    out = [core.ArmParams, core.DisturbanceParams, core.SinusoidReference, core.SimSettings,
           core.SafetyParams, core.DisturbanceObserverParams, core.PDParams,
           core.ComputedTorqueParams]
    for n in NS:
        out += [core.FVParams_[n], core.BacksteppingParams_[n]]
    return out


CLASSES = _classes()
CONTROLLERS = [core.PDController, core.ComputedTorqueController] + [
    c for n in NS for c in (core.FVController_[n], core.BacksteppingController_[n])]


def _make(cls):
    if cls is core.ReferenceSample:
        return cls([0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
    return cls()


def _state(obj) -> bytes:
    return pickle.dumps(obj)


def _leaves(cls, prefix=()):
    """(path tuple, field dict, owning class) for every non-group field, groups expanded."""
    for f in cls.__fields__:
        path = prefix + (f["name"],)
        if f["kind"] == "group":
            sub = getattr(core, f["type"], None)
            if sub is not None and hasattr(sub, "__fields__"):
                yield from _leaves(sub, path)
        else:
            yield path, f, cls


def _owner(root, path):
    obj = root
    for p in path[:-1]:
        obj = getattr(obj, p)
    return obj


def _cases():
    for cls in CLASSES:
        for path, f, owner in _leaves(cls):
            yield pytest.param(cls, path, f, owner, id=f"{cls.__name__}.{'.'.join(path)}")


CASES = list(_cases())


def _full(f, value):
    """`value` in the field's shape (an array for vectors and matrices)."""
    if f["shape"] is None:
        return value
    return np.full(f["shape"], value, dtype=float)


def _expect_refused(root, path, value, exc=ValueError):
    owner = _owner(root, path)
    before = _state(root)
    prefix = f"{type(owner).__name__}.{path[-1]}"
    with pytest.raises(exc) as info:
        setattr(owner, path[-1], value)
    assert str(info.value).startswith(prefix), (str(info.value), prefix)
    assert _state(root) == before


def _accepted(f, v, sibling=None):
    """Whether the rule of `f` (read from __fields__) accepts the real value v."""
    if math.isnan(v):
        return False
    if math.isinf(v) and not f["allow_inf"]:
        return False
    lo, hi = f["min"], f["max"]
    if isinstance(lo, str):
        lo = sibling
    if lo is not None and not (v >= lo if f["min_inclusive"] else v > lo):
        return False
    return hi is None or (v <= hi if f["max_inclusive"] else v < hi)


# --- the format ----------------------------------------------------------------------------


@pytest.mark.parametrize("cls", CLASSES + [core.ReferenceSample], ids=lambda c: c.__name__)
def test_fields_format(cls):
    fields = cls.__fields__
    assert isinstance(fields, tuple) and fields
    names = [f["name"] for f in fields]
    assert len(set(names)) == len(names)
    for f in fields:
        assert set(f) == KEYS, f["name"]
        assert f["kind"] in KINDS
        assert isinstance(f["doc"], str) and f["doc"]
        assert isinstance(f["equation"], str)
        if not f["equation"]:
            assert "not in the paper" in f["doc"], f["name"]
        if f["kind"] in ("vector", "matrix", "per_joint"):
            assert f["type"] == "ndarray" and isinstance(f["shape"], tuple)
        else:
            assert f["shape"] is None
        if f["kind"] == "enum":
            members = list(getattr(core, f["type"]).__members__)
            assert f["choices"] == members
        else:
            assert f["choices"] is None
        for end in ("min", "max"):
            v = f[end]
            assert v is None or isinstance(v, (float, str))
            if isinstance(v, str):
                assert v in names, (f["name"], v)
        # The docstring of the property states the rule.
        if f["rule"] and f["kind"] != "group":
            assert f["rule"] in getattr(cls, f["name"]).__doc__


@pytest.mark.parametrize("cls", CLASSES + [core.ReferenceSample], ids=lambda c: c.__name__)
def test_defaults_equal_default_constructed(cls):
    obj = _make(cls)
    for f in cls.__fields__:
        value = getattr(obj, f["name"])
        if f["kind"] == "group":
            assert f["default"] is None
            assert type(value).__name__ == f["type"]
        elif f["kind"] == "enum":
            assert value.name == f["default"]
        elif f["kind"] in ("vector", "matrix", "per_joint"):
            assert value.shape == f["shape"]
            assert value.tolist() == f["default"]
        else:
            assert type(value).__name__ == f["type"]
            assert value == f["default"]


def test_known_rules_read_from_the_list():
    by = {f["name"]: f for f in core.FVParams.__fields__}
    assert by["r1"]["rule"] == "finite and > 0" and by["r1"]["equation"] == "(19)"
    assert by["a_max"]["min"] == "a_min" and by["a_max"]["allow_inf"]
    assert by["a_min"]["max"] == math.inf and not by["a_min"]["max_inclusive"]
    assert by["safety"]["kind"] == "group" and by["safety"]["type"] == "SafetyParams"
    assert by["network"]["type"] == "RbfNetwork_N7_In4"
    s = {f["name"]: f for f in core.SimSettings.__fields__}
    assert s["substeps"]["kind"] == "int" and (s["substeps"]["min"], s["substeps"]["max"]) == (
        0.0, float(core.MAX_SUBSTEPS))  # 0: from the rate
    assert s["duration"]["min"] == "dt"


# --- bad values on every field -------------------------------------------------------------


@pytest.mark.parametrize("cls, path, f, owner", CASES)
def test_nan_refused(cls, path, f, owner):
    if f["kind"] not in ("real", "vector", "matrix"):
        return  # ints, bools, enums hold no NaN (their wrong types: test_wrong_type)
    _expect_refused(_make(cls), path, _full(f, math.nan))


@pytest.mark.parametrize("cls, path, f, owner", CASES)
def test_inf_refused_unless_allowed(cls, path, f, owner):
    if f["kind"] not in ("real", "vector", "matrix"):
        return
    root = _make(cls)
    for v in (math.inf, -math.inf):
        if f["allow_inf"] and _accepted(f, v, sibling=-math.inf):
            continue
        if f["allow_inf"] and isinstance(f["min"], str):
            continue  # -inf against the sibling: covered by test_sibling_bound
        _expect_refused(root, path, _full(f, v))


# Fields whose accepted end values are valid only together with another field (dt with
# duration, hardened_dt with robust_gain_max): their refusals are tested, their acceptance in
# test_simsettings_keyword_order and the hardened tests.
CROSS = {("SimSettings", "dt"), ("FVParams", "hardened_dt")}


def _check_good(cls, path):
    return (cls.__name__.split("_")[0], path[-1]) not in CROSS


@pytest.mark.parametrize("cls, path, f, owner", CASES)
def test_bounds(cls, path, f, owner):
    if f["kind"] not in ("real", "vector", "matrix", "int"):
        return
    good_too = _check_good(cls, path)
    root = _make(cls)
    is_int = f["kind"] == "int"
    lo, hi = f["min"], f["max"]
    if isinstance(lo, (int, float)) and not isinstance(lo, bool) and math.isfinite(lo):
        bad = lo - 1 if is_int else (math.nextafter(lo, -math.inf) if f["min_inclusive"] else lo)
        _expect_refused(root, path, int(bad) if is_int else _full(f, bad))
        good = lo if f["min_inclusive"] else (lo + 1 if is_int else math.nextafter(lo, math.inf))
        if good_too:
            _set_ok(root, path, int(good) if is_int else _full(f, good))
    if isinstance(hi, (int, float)) and math.isfinite(hi):
        bad = hi + 1 if is_int else (math.nextafter(hi, math.inf) if f["max_inclusive"] else hi)
        _expect_refused(_make(cls), path, int(bad) if is_int else _full(f, bad))
        if good_too:
            _set_ok(_make(cls), path, int(hi) if is_int else _full(f, hi if f["max_inclusive"] else
                                                            math.nextafter(hi, -math.inf)))


def _set_ok(root, path, value):
    owner = _owner(root, path)
    setattr(owner, path[-1], value)
    got = getattr(owner, path[-1])
    assert np.array_equal(np.asarray(got), np.asarray(value))


@pytest.mark.parametrize("cls, path, f, owner", CASES)
def test_sibling_bound(cls, path, f, owner):
    if not isinstance(f["min"], str):
        return
    # Make the sibling finite first (a valid change on its own), then go below it.
    if cls is core.SimSettings:  # duration >= dt: dt is finite already
        root = _make(cls)
        lower = root.dt
    else:
        root = _make(cls)
        sib = _owner(root, path)
        setattr(sib, f["min"], _full(f, 1.0))
        lower = 1.0
    below = math.nextafter(lower, -math.inf)
    assert not _accepted(f, below, sibling=lower)
    _expect_refused(root, path, _full(f, below))
    _set_ok(root, path, _full(f, lower))  # equal to the sibling: accepted


@pytest.mark.parametrize("cls, path, f, owner", CASES)
def test_wrong_type(cls, path, f, owner):
    wrong = {"real": "1.0", "int": 1.5, "bool": 1, "enum": 0, "vector": "ab",
             "matrix": "ab", "per_joint": "ab"}[f["kind"]]
    _expect_refused(_make(cls), path, wrong, exc=TypeError)


@pytest.mark.parametrize("cls, path, f, owner", CASES)
def test_wrong_shape(cls, path, f, owner):
    if f["kind"] not in ("vector", "matrix", "real", "per_joint"):
        return
    shape = (3,) if f["kind"] == "real" else tuple(d + 1 for d in f["shape"])
    _expect_refused(_make(cls), path, np.zeros(shape))


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_groups_refuse_other_types(cls):
    for f in cls.__fields__:
        if f["kind"] == "group":
            _expect_refused(_make(cls), (f["name"],), "nonsense", exc=TypeError)


# --- through the keyword constructor and through a controller's live view -----------------


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_keyword_construction_refuses_bad_values(cls):
    for f in cls.__fields__:
        if f["kind"] not in ("real", "vector", "matrix"):
            continue
        with pytest.raises(ValueError) as info:
            cls(**{f["name"]: _full(f, math.nan)})
        assert str(info.value).startswith(f"{cls.__name__}.{f['name']}"), str(info.value)


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_keyword_order_does_not_matter(cls):
    obj = _make(cls)
    kw = {f["name"]: getattr(obj, f["name"]) for f in cls.__fields__}
    forward = cls(**kw)
    backward = cls(**dict(reversed(list(kw.items()))))
    assert _state(forward) == _state(backward) == _state(obj)


def test_simsettings_keyword_order():
    a = core.SimSettings(dt=100, duration=1000)
    b = core.SimSettings(duration=1000, dt=100)
    assert (a.dt, a.duration) == (b.dt, b.duration) == (100.0, 1000.0)
    with pytest.raises(ValueError, match=r"^SimSettings\.duration: must be finite, >= dt"):
        core.SimSettings(duration=10, dt=100)


@pytest.mark.parametrize("ctrl_cls", CONTROLLERS, ids=lambda c: c.__name__)
def test_controller_params_view_refuses_and_keeps_the_controller(ctrl_cls):
    ctrl = ctrl_cls()
    pcls = type(ctrl.params)
    before = pickle.dumps(ctrl.params)
    tau = ctrl.step(0.0, [0.3, 0.7], [0.0, 0.0], core.SinusoidReference().sample(0.0), 1e-3)
    ctrl.reset()
    for path, f, _owner_cls in _leaves(pcls):
        if f["kind"] not in ("real", "vector", "matrix"):
            continue
        view = _owner(ctrl.params, path)
        with pytest.raises(ValueError) as info:
            setattr(view, path[-1], _full(f, math.nan))
        assert str(info.value).startswith(f"{type(view).__name__}.{path[-1]}")
    assert pickle.dumps(ctrl.params) == before
    again = ctrl.step(0.0, [0.3, 0.7], [0.0, 0.0], core.SinusoidReference().sample(0.0), 1e-3)
    assert np.array_equal(tau, again)


def test_unknown_keyword_and_positional_refused():
    with pytest.raises(TypeError, match=r"^FVParams_N7: unknown field 'bogus'"):
        core.FVParams(bogus=1.0)
    with pytest.raises(TypeError, match=r"^ArmParams: takes keyword arguments only"):
        core.ArmParams(1.0)
