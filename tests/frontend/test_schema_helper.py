"""armctl.schema over the ``__fields__`` format, on small stand-in classes that follow it (a
group returned as a copy, as some bindings do, and a leaf that refuses bad values)."""

from __future__ import annotations

import enum
import math

import pytest
from armctl import schema


def _entry(name, kind="real", type_="float", default=1.0, **kw):
    d = {"name": name, "kind": kind, "type": type_, "default": default, "shape": None,
         "unit": "1", "rule": "finite and > 0", "min": 0.0, "max": None,
         "min_inclusive": False, "max_inclusive": False, "allow_inf": False, "choices": None,
         "doc": f"the {name}", "equation": "(19)", "settable": True}
    d.update(kw)
    return d


class Inner:
    __fields__ = (_entry("tau_max", kind="vector", type_="ndarray", default=[1.0, 2.0],
                         shape=(2,), unit="N m", allow_inf=True, rule="> 0 (or +inf)"),
                  _entry("gain"))

    def __init__(self):
        self._tau_max = [1.0, 2.0]
        self._gain = 1.0

    @property
    def gain(self):
        return self._gain

    @gain.setter
    def gain(self, v):
        if not (isinstance(v, float) and math.isfinite(v) and v > 0):
            raise ValueError(f"Inner.gain: must be finite and > 0 (got {v!r})")
        self._gain = v

    tau_max = property(lambda self: list(self._tau_max),
                       lambda self, v: setattr(self, "_tau_max", list(v)))


class Outer:
    __fields__ = (_entry("r1"), _entry("n", kind="int", type_="int", default=3),
                  _entry("law", kind="enum", type_="Law", default="consistent",
                         choices=["consistent", "printed"], unit=""),
                  _entry("safety", kind="group", type_="Inner", default=None, unit=""))

    def __init__(self):
        self.r1, self.n, self.law = 1.0, 3, "consistent"
        self._safety = Inner()

    @property
    def safety(self):  # a copy, as a by-value binding returns it
        c = Inner()
        c._tau_max, c._gain = list(self._safety._tau_max), self._safety._gain
        return c

    @safety.setter
    def safety(self, v):
        self._safety = v


def test_fields_flatten_groups_in_order_from_class_and_object():
    for src in (Outer, Outer()):
        paths = [f.path for f in schema.fields(src)]
        assert paths == ["r1", "n", "law", "safety.tau_max", "safety.gain"]
    with_groups = [f.path for f in schema.fields(Outer, groups=True)]
    assert with_groups == ["r1", "n", "law", "safety", "safety.tau_max", "safety.gain"]
    f = schema.field_map(Outer)["safety.tau_max"]
    assert f.shape == (2,) and f.allow_inf and f.group == "safety" and not f.numeric
    assert schema.field_map(Outer, )["n"].numeric


def test_no_fields_is_a_type_error():
    with pytest.raises(TypeError, match="no __fields__"):
        schema.fields(object)


def test_set_path_through_a_copied_group_and_error_renamed():
    o = Outer()
    schema.set_path(o, "safety.gain", 4.0)
    assert schema.get_path(o, "safety.gain") == 4.0
    with pytest.raises(ValueError, match=r"^safety\.gain: must be finite and > 0"):
        schema.set_path(o, "safety.gain", -1.0)
    assert schema.get_path(o, "safety.gain") == 4.0  # unchanged


@pytest.mark.parametrize("path, value, exc", [
    ("r1", True, TypeError), ("r1", "1", TypeError), ("r1", math.nan, ValueError),
    ("n", 3.0, TypeError), ("n", True, TypeError), ("law", "other", ValueError),
    ("law", 1, TypeError), ("safety.tau_max", [1.0], ValueError),
    ("safety.tau_max", [1.0, math.nan], ValueError), ("safety.tau_max", "ab", TypeError),
    ("safety.tau_max", [True, 1.0], TypeError), ("safety.gain", math.inf, ValueError),
])
def test_check_refuses_and_names_the_field(path, value, exc):
    f = schema.field_map(Outer)[path]
    with pytest.raises(exc, match=f"^{path}:"):
        schema.check(f, value)


def test_check_accepts_and_normalises():
    fm = schema.field_map(Outer)
    assert schema.check(fm["r1"], 2) == 2.0 and isinstance(schema.check(fm["r1"], 2), float)
    assert schema.check(fm["safety.tau_max"], (math.inf, 3)) == [math.inf, 3.0]
    assert schema.check(fm["law"], "printed") == "printed"
    inf_ok = schema.Field(**{**schema.field_map(Outer)["r1"].__dict__, "allow_inf": True})
    assert schema.check(inf_ok, -math.inf) == -math.inf
    with pytest.raises(ValueError, match="r1: must not be NaN"):
        schema.check(inf_ok, math.nan)


@pytest.mark.parametrize("path, text, value", [
    ("r1", "2.5", 2.5), ("n", "4", 4), ("law", "printed", "printed"),
    ("safety.tau_max", "50,inf", [50.0, math.inf]),
])
def test_parse_text(path, text, value):
    assert schema.parse_text(schema.field_map(Outer)[path], text) == value


@pytest.mark.parametrize("path, text", [("r1", "x"), ("n", "4.5"), ("law", "no"),
                                        ("safety.tau_max", "1"), ("r1", "nan")])
def test_parse_text_errors_name_the_field(path, text):
    with pytest.raises(ValueError, match=f"^{path}:"):
        schema.parse_text(schema.field_map(Outer)[path], text)


def test_markdown_table_has_one_table_per_group():
    text = schema.markdown_table(Outer, "Outer")
    assert "### Outer\n" in text and "### Outer — `safety`" in text
    assert "| `safety.tau_max` | [1.0, 2.0] | N m | > 0 (or +inf) | the tau_max | (19) |" in text


# ---------------------------------------------------------------------------------------------
# armctl.overrides: nested or dotted overrides, checked against the schema, built whole


class Limits:
    __fields__ = (_entry("lo", default=0.0, rule="finite", min=None),
                  _entry("hi", default=1.0, rule=">= lo", min="lo"))

    def __init__(self, lo=0.0, hi=1.0):
        if not hi >= lo:  # a cross-field rule: only a whole-object check sees it right
            raise ValueError(f"Limits.hi: must be >= lo (got {hi!r})")
        self.lo, self.hi = lo, hi


class Params:
    __fields__ = (_entry("r1", default=10.0),
                  _entry("law", kind="enum", type_="Law", default="consistent",
                         choices=["consistent", "printed"], unit=""),
                  _entry("limits", kind="group", type_="Limits", default=None, unit=""),
                  _entry("derived", settable=False))

    def __init__(self, r1=10.0, law=None, limits=None):
        if not r1 > 0:
            raise ValueError(f"Params.r1: must be finite and > 0 (got {r1!r})")
        self.r1, self.law = r1, law if law is not None else Law.consistent
        self.limits = limits if limits is not None else Limits()
        self.derived = 2 * r1


class Law(enum.Enum):  # a bound enum: members by name
    consistent = 0
    printed = 1


def test_flatten_nested_and_dotted_are_one_form():
    from armctl import overrides

    assert overrides.flatten("gains", {"limits": {"hi": 5}, "r1": 2}) == \
        overrides.flatten("gains", {"limits.hi": 5, "r1": 2})
    with pytest.raises(ValueError, match=r"gains\.limits\.hi: given twice"):
        overrides.flatten("gains", {"limits": {"hi": 5}, "limits.hi": 6})
    with pytest.raises(TypeError, match="gains: expected a dict"):
        overrides.flatten("gains", [("r1", 2)])


@pytest.mark.parametrize("given, message", [
    ({"r2": 1.0}, r"gains\.r2: unknown field \(known: r1, law, limits\.lo, limits\.hi\)"),
    ({"derived": 1.0}, r"gains\.derived: read-only field"),
    ({"limits": {"hi": "5"}}, r"gains\.limits\.hi: expected a number"),
    ({"law": "other"}, r"gains\.law: expected one of consistent, printed"),
])
def test_check_names_group_and_path(given, message):
    from armctl import overrides

    with pytest.raises((TypeError, ValueError), match=message):
        overrides.check("gains", given, schema.field_map(Params))


def test_build_core_is_whole_object_and_order_free():
    from armctl import overrides

    fm = schema.field_map(Params)
    # lo above the default hi: set one at a time in this order it would fail; whole, it holds
    for given in ({"limits.lo": 3.0, "limits.hi": 4.0}, {"limits.hi": 4.0, "limits.lo": 3.0}):
        p = overrides.build_core(Params, overrides.check("gains", given, fm), where="gains.")
        assert (p.limits.lo, p.limits.hi, p.r1) == (3.0, 4.0, 10.0)
    base = Params(r1=7.0, law=Law.printed)
    p = overrides.build_core(Params, {"limits.hi": 2.0}, base)
    assert (p.r1, p.law, p.limits.hi) == (7.0, Law.printed, 2.0)  # the base kept
    assert overrides.build_core(Params, {"law": "printed"}).law == Law.printed
    with pytest.raises(ValueError, match=r"^gains\.limits\.hi: must be >= lo"):
        overrides.build_core(Params, {"limits.lo": 3.0}, where="gains.")
    with pytest.raises(ValueError, match=r"^gains\.r1: must be finite and > 0"):
        overrides.build_core(Params, {"r1": -1.0}, where="gains.")
