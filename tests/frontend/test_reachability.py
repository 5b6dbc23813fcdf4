"""Every field of every group is reachable above the bindings: each field listed in the
schema (``__fields__`` of the bound classes) is set to a valid non-default value through
``armctl.simulate``, a TOML scenario, ``--set`` and a one-row sweep, and read back from the
compiled objects the run was made of (:func:`armctl.simulation.core_objects`). The generated
docs/PARAMETERS.md is the one checked in."""

from __future__ import annotations

import json
import math
from pathlib import Path

import armctl_core as core  # required: never skipped (conftest.py)
import numpy as np
import pytest
from armctl import schema, simulate
from armctl import sweep as S
from armctl.cli import build_parser
from armctl.cli_simulate import scenario_from_args
from armctl.registry import REGISTRY
from armctl.scenario import to_simulate_kwargs
from armctl.simulation import core_objects, group_fields

ROOT = Path(__file__).resolve().parents[2]
SHORT = {"duration": 0.005, "dt": 1e-3}
CONTROLLERS = [n for n, s in REGISTRY.items() if s.core_params is not None]
GROUPS = ("gains", "arm", "nominal", "disturbance", "reference")
#: Fields valid off their default only together with another (a cross-field rule): set both.
#: hardened_dt > 0 marks hardened params, whose robust_gain_max must be below the preset's cap.
COMPANIONS = {("gains", "hardened_dt"): {"robust_gain_max": 0.05}}


def _bounds(f: schema.Field, fm: dict):
    def sibling(name):
        return fm[f"{f.group}.{name}" if f.group else name].default

    lo = sibling(f.min) if isinstance(f.min, str) else f.min
    hi = sibling(f.max) if isinstance(f.max, str) else f.max
    return lo, hi


def _scalar(x: float, lo, hi, kind: str):
    """A value != x inside (lo, hi), away from the bounds."""
    lo = -math.inf if lo is None else lo
    hi = math.inf if hi is None else hi
    if not math.isfinite(x):
        x = (lo + 1.0) if math.isfinite(lo) else ((hi - 1.0) if math.isfinite(hi) else 0.0)
        if math.isfinite(lo) and math.isfinite(hi):
            x = 0.5 * (lo + hi)
        return int(round(x)) if kind == "int" else x
    for cand in (x * 1.25 + 0.125, x * 0.75, x + 1.0, 0.5 * (x + lo) if math.isfinite(lo)
                 else x - 1.0):
        if kind == "int":
            cand = int(round(cand))
        if cand != x and lo < cand < hi:
            return cand
    raise AssertionError(f"no non-default value for {x} in ({lo}, {hi})")


def nondefault(f: schema.Field, fm: dict):
    lo, hi = _bounds(f, fm)
    if f.kind in ("real", "int"):
        return _scalar(float(f.default), lo, hi, f.kind)
    if f.kind == "bool":
        return not f.default
    if f.kind == "enum":
        return next(c for c in f.choices if c != f.default)
    arr = np.asarray(f.default, dtype=float)
    flat = [_scalar(float(v), lo if not isinstance(lo, list) else None,
                    hi if not isinstance(hi, list) else None, "real") for v in arr.ravel()]
    return np.asarray(flat).reshape(arr.shape).tolist()


def cases():
    out = []
    for c in CONTROLLERS:
        for group in GROUPS:
            fm = group_fields(group, c)
            for path, f in fm.items():
                if f.settable and not (group != "gains" and c != "fv"):  # plant groups once
                    out.append(pytest.param(c, group, path, id=f"{c}-{group}.{path}"))
    return out


def _target(group, controller, cfg):
    init = dict(cfg.get("initial", {}))
    ctrl, arm, dist, ref, _settings, _ = core_objects(controller, cfg, None, None, init)
    return {"gains": ctrl.params, "nominal": ctrl.params.nominal, "arm": arm,
            "disturbance": dist, "reference": ref}[group]


def _plain(v):
    if hasattr(v, "name") and not isinstance(v, (int, float)):
        return v.name
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v


def _reached(result_config, controller, group, path, value):
    obj = _target(group, controller, result_config)
    got = _plain(schema.get_path(obj, path))
    if isinstance(value, list):
        np.testing.assert_array_equal(np.asarray(got, dtype=float), np.asarray(value))
    elif isinstance(got, list):  # a per-joint gain given one number: every joint
        np.testing.assert_array_equal(np.asarray(got, dtype=float),
                                      np.full(len(got), float(value)))
    else:
        assert got == value, (group, path, got, value)


def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    return "inf" if v == math.inf else ("-inf" if v == -math.inf else repr(v))


def _text(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list):
        rows = v if v and isinstance(v[0], list) else [v]
        return ";".join(",".join(repr(float(x)) for x in r) for r in rows)
    return str(v)


@pytest.mark.parametrize("controller, group, path", cases())
def test_every_field_reaches_the_core_by_every_route(controller, group, path, tmp_path):
    fm = group_fields(group, controller)
    f = fm[path]
    value = schema.check(f, nondefault(f, fm))
    assert value != f.default
    extra = COMPANIONS.get((group, path), {})
    # 1. armctl.simulate, dotted
    r = simulate(controller, **SHORT, **{group: {path: value, **extra}})
    _reached(r.config, controller, group, path, value)
    # 2. a TOML scenario, a table per group
    head, _, leaf = path.rpartition(".")
    table = f"[{group}.{head}]" if head else f"[{group}]"
    (tmp_path / "s.toml").write_text(
        f'controller = "{controller}"\nduration = 0.005\nrate = 1000.0\n{table}\n'
        f"{leaf} = {_toml(value)}\n" + "".join(f"{k} = {_toml(v)}\n" for k, v in extra.items()))
    args = build_parser().parse_args(["simulate", "--scenario", str(tmp_path / "s.toml")])
    r = simulate(**to_simulate_kwargs(scenario_from_args(args)))
    _reached(r.config, controller, group, path, value)
    # 3. --set group.field=value
    args = build_parser().parse_args(["simulate", "--controller", controller, "--duration",
                                      "0.005", "--set", f"{group}.{path}={_text(value)}",
                                      *[a for k, v in extra.items()
                                        for a in ("--set", f"{group}.{k}={_text(v)}")]])
    r = simulate(**to_simulate_kwargs(scenario_from_args(args)))
    _reached(r.config, controller, group, path, value)
    # 4. a one-row sweep: numeric fields through the study, the run's own kwargs checked
    if f.numeric:
        study = S.Study(controllers=[controller], duration=0.005, t_from=0.0,
                        parameters={f"{group}.{path}": value,
                                    **{f"{group}.{k}": v for k, v in extra.items()}})
        (run,) = S.build_runs(study)
        kw = S._simulate_kwargs(run, study.as_dict())
        r = simulate(controller, **kw)
        _reached(r.config, controller, group, path, value)
        row = S.run_one(run, study.as_dict())
        assert row["status"] != "error", row["message"]  # it ran (a field may stop it)


def test_unknown_fields_are_named_by_every_route(tmp_path):
    with pytest.raises(ValueError, match=r"gains\.safety\.nope: unknown field"):
        simulate("fv", **SHORT, gains={"safety": {"nope": 1.0}})
    (tmp_path / "s.toml").write_text('controller = "fv"\n[arm]\nmass = 1.0\n')
    args = build_parser().parse_args(["simulate", "--scenario", str(tmp_path / "s.toml")])
    with pytest.raises(ValueError, match=r"arm\.mass: unknown field"):
        scenario_from_args(args)
    args = build_parser().parse_args(["simulate", "--set", "nominal.zz=1"])
    with pytest.raises(Exception, match=r"nominal\.zz: unknown field"):
        scenario_from_args(args)
    with pytest.raises(ValueError, match=r"parameters\.gains\.kp: not a field of fv"):
        S.Study(controllers=["pd", "fv"], parameters={"gains.kp": 1.0})


def test_plant_and_nominal_are_set_separately():
    r = simulate("fv", **SHORT, arm={"m1": 3.0}, nominal={"m2": 0.4})
    ctrl, arm, *_ = core_objects("fv", r.config, None, None, r.config["initial"])
    assert arm.m1 == 3.0 and arm.m2 == group_fields("arm")["m2"].default
    expected = core.nominal(arm, 0.6)
    assert ctrl.params.nominal.m1 == expected.m1  # known fraction of the changed plant
    assert ctrl.params.nominal.m2 == 0.4  # given explicitly


def test_parameters_md_is_generated_and_current():
    text = schema.markdown()
    assert (ROOT / "docs" / "PARAMETERS.md").read_text() == text, (
        "docs/PARAMETERS.md is stale: python -m armctl.schema --markdown > docs/PARAMETERS.md")
    for c in CONTROLLERS:
        for path in group_fields("gains", c):
            assert f"`{path}`" in text
