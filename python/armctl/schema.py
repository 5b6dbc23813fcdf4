"""The parameter schema seen from Python: every settable field of a bound params class.

Each bound params/settings class of ``armctl_core`` describes its fields in ``__fields__``, a
tuple of dicts in definition order (name, kind, type, default, shape, unit, rule, min, max,
min_inclusive, max_inclusive, allow_inf, choices, doc, equation, settable), derived from the one
field list beside the C++ struct. This module flattens that description (nested groups such as
``safety`` or ``observer`` become dotted paths, ``"safety.tau_max"``), reads and writes a field by
its path, checks plain values (the one place the front end's type rules live) and writes the
parameter reference ``docs/PARAMETERS.md`` (``python -m armctl.schema --markdown``).

Type rules, the same for ``armctl.simulate``, TOML scenarios, ``--set`` and sweeps: a ``real``
takes an int or a float (never a bool or a string), an ``int`` an int only (``7.0``, ``7.9`` and
``"7"`` are refused), a ``bool`` True/False only, an ``enum`` one of its member names, a
``vector``/``matrix`` a (nested) sequence of reals of the field's shape, a ``per_joint`` gain
(a diagonal gain: r1, r2, kp, kd) a real (the same on every joint) or a sequence of one real per
joint. A wrong type is a TypeError, a wrong shape or value a ValueError; each message starts with
the field's name. A sweep varies a per-joint gain by a number, set on every joint.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

#: The keys of one ``__fields__`` entry (the schema's format; nothing else is read).
KEYS = ("name", "kind", "type", "default", "shape", "unit", "rule", "min", "max",
        "min_inclusive", "max_inclusive", "allow_inf", "choices", "doc", "equation", "settable")


@dataclass(frozen=True)
class Field:
    """One field of a params class, ``path`` its dotted name from the class it was listed
    from (``"safety.tau_max"``); the other attributes are the keys of ``__fields__``."""

    path: str
    name: str
    kind: str
    type: str
    default: Any
    shape: tuple | None
    unit: str
    rule: str
    min: float | str | None
    max: float | str | None
    min_inclusive: bool
    max_inclusive: bool
    allow_inf: bool
    choices: tuple | None
    doc: str
    equation: str
    settable: bool

    @property
    def group(self) -> str:
        """The dotted path of the group holding the field ("" at the top)."""
        return self.path.rpartition(".")[0]

    @property
    def numeric(self) -> bool:
        """Whether the field takes a single number (what a sweep can vary; a per-joint gain
        takes it on every joint)."""
        return self.kind in ("real", "int", "per_joint")


def raw_fields(cls_or_obj) -> tuple[dict, ...]:
    """The ``__fields__`` of a bound class or object; TypeError when it has none."""
    cls = cls_or_obj if isinstance(cls_or_obj, type) else type(cls_or_obj)
    raw = getattr(cls, "__fields__", None)
    if not isinstance(raw, tuple):
        raise TypeError(f"{cls.__name__}: not a params class of the schema (no __fields__)")
    return tuple(_scalar_default(d) for d in raw)


def _scalar_default(d: Mapping) -> Mapping:
    """A per-joint gain whose default is the same on every joint (the paper's scalar) with
    that number as its default: what ``gains=``, TOML and the docs give for it."""
    default = d.get("default")
    if d.get("kind") == "per_joint" and isinstance(default, list) and default and all(
            v == default[0] for v in default):
        return {**d, "default": float(default[0])}
    return d


def _field(path: str, d: Mapping) -> Field:
    missing = [k for k in KEYS if k not in d]
    if missing:
        raise ValueError(f"{path}: __fields__ entry lacks {', '.join(missing)}")
    shape = tuple(d["shape"]) if d["shape"] is not None else None
    choices = tuple(d["choices"]) if d["choices"] is not None else None
    return Field(path=path, shape=shape, choices=choices,
                 **{k: d[k] for k in KEYS if k not in ("shape", "choices")})


def _nested_class(owner: type, type_name: str) -> type:
    module = sys.modules.get(owner.__module__)
    cls = getattr(module, type_name, None) if module is not None else None
    if not isinstance(cls, type):
        raise TypeError(f"{owner.__name__}: group class {type_name!r} not found in "
                        f"{owner.__module__}")
    return cls


def fields(cls_or_obj, prefix: str = "", *, groups: bool = False) -> list[Field]:
    """Every field of a bound params class or object, in definition order, nested groups
    expanded to dotted paths (``prefix`` + "safety.tau_max"). ``groups=True`` also lists each
    group itself (kind "group") just before its fields."""
    out: list[Field] = []
    if isinstance(cls_or_obj, type):  # walk a default object: its groups' real classes
        try:
            cls_or_obj = cls_or_obj()
        except Exception:  # noqa: BLE001 - not default-constructible: walk the classes
            pass
    # depth first, in order: an explicit stack of iterators instead of recursion
    iters = [iter(raw_fields(cls_or_obj))]
    owners = [(cls_or_obj, prefix)]
    while iters:
        try:
            d = next(iters[-1])
        except StopIteration:
            iters.pop()
            owners.pop()
            continue
        owner, pre = owners[-1]
        f = _field(pre + d["name"], d)
        if f.kind != "group":
            out.append(f)
            continue
        if groups:
            out.append(f)
        if isinstance(owner, type):
            child = _nested_class(owner, f.type)
        else:
            child = getattr(owner, f.name)
        if not isinstance(getattr(child, "__fields__", None), tuple):
            continue  # an object without a field list (the RBF network): set as a whole
        iters.append(iter(raw_fields(child)))
        owners.append((child, f.path + "."))
    return out


def field_map(cls_or_obj) -> dict[str, Field]:
    """:func:`fields` by path."""
    return {f.path: f for f in fields(cls_or_obj)}


def get_path(obj, path: str):
    """The value of the field at the dotted ``path`` of ``obj``."""
    for name in path.split("."):
        obj = getattr(obj, name)
    return obj


def set_path(obj, path: str, value) -> None:
    """Sets the field at the dotted ``path`` of ``obj`` to ``value``. The leaf is set on its
    group, and each group is assigned back to its parent, so it works whether a bound group
    attribute returns a reference or a copy. A refused value leaves ``obj`` unchanged and
    raises the binding's error, renamed to start with ``path``."""
    names = path.split(".")
    chain = [obj]
    for name in names[:-1]:
        chain.append(getattr(chain[-1], name))
    try:
        setattr(chain[-1], names[-1], value)
        for parent, name, child in zip(reversed(chain[:-1]), reversed(names[:-1]),
                                       reversed(chain[1:])):
            setattr(parent, name, child)
    except (TypeError, ValueError) as exc:
        raise type(exc)(_renamed(str(exc), path)) from None


def _renamed(message: str, path: str) -> str:
    """``message`` starting with ``path``: a leading "<Class>.<...>.<leaf>: " is replaced."""
    head, sep, rest = message.partition(": ")
    leaf = path.rpartition(".")[2]
    if sep and " " not in head and head.split(".")[-1] == leaf:
        return f"{path}: {rest}"
    return message if message.startswith(f"{path}:") else f"{path}: {message}"


# ---------------------------------------------------------------------------------------------
# Checks of plain values (front-end arguments, TOML values, parsed --set text)


def _is_bool(value) -> bool:
    return isinstance(value, (bool, np.bool_))


def real(name: str, value, *, finite: bool = True, allow_inf: bool = False) -> float:
    """A real number (int or float, never a bool or a string) as a float; ``finite`` refuses
    NaN and +-Inf, ``allow_inf`` NaN only (a field accepting +-inf); with neither, any float
    (the caller checks)."""
    if _is_bool(value) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name}: expected a number, got {type(value).__name__} {value!r}")
    try:
        out = float(value)
    except OverflowError:
        raise ValueError(f"{name}: integer too large for a float, got {value!r}") from None
    if finite and not math.isfinite(out):
        raise ValueError(f"{name}: must be finite, got {value!r}")
    if allow_inf and math.isnan(out):
        raise ValueError(f"{name}: must not be NaN, got {value!r}")
    return out


def integer(name: str, value) -> int:
    """An integer (never a float, a bool or a string)."""
    if _is_bool(value) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}: expected an integer, got {type(value).__name__} {value!r}")
    return int(value)


def boolean(name: str, value) -> bool:
    """True or False (never 0/1 or a string)."""
    if not _is_bool(value):
        raise TypeError(f"{name}: expected true or false, got {type(value).__name__} "
                        f"{value!r}")
    return bool(value)


def choice(name: str, value, allowed) -> str:
    """One of ``allowed`` (strings)."""
    if not isinstance(value, str):
        raise TypeError(f"{name}: expected one of {', '.join(allowed)}, got "
                        f"{type(value).__name__} {value!r}")
    if value not in allowed:
        raise ValueError(f"{name}: expected one of {', '.join(allowed)}, got {value!r}")
    return value


def array(name: str, value, shape: tuple, *, allow_inf: bool = False) -> list:
    """A (nested) sequence of reals of ``shape`` as nested lists of floats (no strings, no
    bools, finite unless ``allow_inf``, where NaN is still refused)."""
    if isinstance(value, (str, bytes)) or _is_bool(value):
        raise TypeError(f"{name}: expected an array of shape {shape}, got "
                        f"{type(value).__name__} {value!r}")
    if isinstance(value, (list, tuple)) and any(_is_bool(v) for v in np.ravel(
            np.asarray(value, dtype=object))):
        raise TypeError(f"{name}: expected numbers, got a bool in {value!r}")
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError):
        raise ValueError(f"{name}: expected an array of shape {shape}, got {value!r}") from None
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"{name}: expected numbers, got dtype {arr.dtype}")
    if arr.shape != tuple(shape):
        raise ValueError(f"{name}: expected shape {tuple(shape)}, got {arr.shape}")
    arr = arr.astype(float)
    if np.isnan(arr).any() or (not allow_inf and not np.isfinite(arr).all()):
        raise ValueError(f"{name}: contains NaN" + ("" if allow_inf else " or Inf"))
    return arr.tolist()


def check(field: Field, value, name: str | None = None):
    """``value`` checked for the type and shape of ``field`` (its range is the binding's to
    check, with the schema's rule text), as plain Python: float, int, bool, an enum member
    name, or nested lists."""
    name = name or field.path
    if field.kind == "real":
        return real(name, value, finite=not field.allow_inf, allow_inf=field.allow_inf)
    if field.kind == "int":
        return integer(name, value)
    if field.kind == "bool":
        return boolean(name, value)
    if field.kind == "enum":
        return choice(name, value, field.choices or ())
    if field.kind == "per_joint":
        if isinstance(value, (str, bytes)) or _is_bool(value) or np.ndim(value) == 0:
            return real(name, value, finite=not field.allow_inf, allow_inf=field.allow_inf)
        return array(name, value, field.shape or (), allow_inf=field.allow_inf)
    if field.kind in ("vector", "matrix"):
        return array(name, value, field.shape or (), allow_inf=field.allow_inf)
    raise TypeError(f"{name}: a group, not a value (give its fields, e.g. {name}.<field>)")


def parse_text(field: Field, text: str, name: str | None = None):
    """The value of ``--set path=text`` for ``field``: a number, an integer, true/false, an
    enum member name, or comma-separated numbers for a vector (rows separated by ``;`` for a
    matrix); a per-joint gain a number (every joint) or one number per joint, ``1,2`` or
    ``[1,2]``; ``inf``/``-inf`` where the field accepts them. ValueError names the field."""
    name = name or field.path
    t = text.strip()
    try:
        if field.kind == "real":
            return check(field, float(t), name)
        if field.kind == "int":
            return check(field, int(t), name)
        if field.kind == "bool":
            if t.lower() not in ("true", "false"):
                raise ValueError
            return t.lower() == "true"
        if field.kind == "enum":
            return check(field, t, name)
        if field.kind == "per_joint":
            inner = t[1:-1] if t.startswith("[") and t.endswith("]") else t
            if "," not in inner and inner == t:
                return check(field, float(t), name)
            return check(field, [float(v) for v in inner.split(",")], name)
        if field.kind in ("vector", "matrix"):
            rows = [[float(v) for v in row.split(",")] for row in t.split(";")]
            return check(field, rows[0] if field.kind == "vector" else rows, name)
    except (TypeError, ValueError) as exc:
        if str(exc).startswith(f"{name}:"):
            raise ValueError(str(exc)) from None
        raise ValueError(f"{name}: expected {_expected(field)}, got {text!r}") from None
    raise ValueError(f"{name}: a group, not a value (set its fields, e.g. {name}.<field>)")


def _expected(field: Field) -> str:
    return {"real": "a number", "int": "an integer", "bool": "true or false",
            "enum": "one of " + ", ".join(field.choices or ()),
            "vector": "comma-separated numbers", "matrix": "rows a,b;c,d",
            "per_joint": "a number or one per joint, 1,2 or [1,2]"}.get(field.kind,
                                                                                field.kind)


# ---------------------------------------------------------------------------------------------
# docs/PARAMETERS.md


def _cell(v) -> str:
    if v is None:
        return ""
    text = v if isinstance(v, str) else repr(v)
    return text.replace("|", "\\|").replace("\n", " ")


def markdown_table(cls_or_obj, title: str, prefix: str = "") -> str:
    """One markdown table per group of ``cls_or_obj``: name, default, unit, rule, meaning,
    equation."""
    groups: dict[str, list[Field]] = {}
    for f in fields(cls_or_obj, prefix):
        groups.setdefault(f.group, []).append(f)
    parts = []
    for group, items in groups.items():
        parts.append(f"### {title}" + (f" — `{group}`" if group else ""))
        parts.append("")
        parts.append("| field | default | unit | rule | meaning | paper |")
        parts.append("|---|---|---|---|---|---|")
        for f in items:
            ro = " (read-only)" if not f.settable else ""
            parts.append(f"| `{f.path}` | {_cell(f.default)} | {_cell(f.unit)} | "
                         f"{_cell(f.rule)}{ro} | {_cell(f.doc)} | {_cell(f.equation)} |")
        parts.append("")
    return "\n".join(parts)


def parameter_classes() -> list[tuple[str, str, object]]:
    """(title, group of ``armctl.simulate``, bound class) of everything a run is made of:
    the plant, the disturbance, the reference, the settings and each controller's params
    (N = 7 for a controller with a network)."""
    import armctl_core as core

    from armctl.registry import REGISTRY

    out = [("Plant (`arm=`; the controller's `nominal=` has the same fields)", "arm",
            core.ArmParams),
           ("Disturbance (`disturbance=`)", "disturbance", core.DisturbanceParams),
           ("Reference trajectory (`reference=`)", "reference", core.SinusoidReference),
           ("Run settings (the arguments `dt`, `substeps`, `duration`, `q0`, `qd0`; `[settings]` "
            "in a scenario)", "settings", core.SimSettings)]
    for name, spec in REGISTRY.items():
        if spec.core_params is not None:
            n = 7 if spec.has_network else None
            out.append((f"Controller `{name}` (`gains=`)", "gains", spec.core_params_class(n)))
    return out


def markdown() -> str:
    """The text of docs/PARAMETERS.md, generated from ``__fields__``."""
    head = [
        "# Parameters",
        "",
        "Every field of every parameter group, generated from the field lists of the C++ "
        "structs by `python -m armctl.schema --markdown > docs/PARAMETERS.md` (a test fails "
        "when this file is stale). The default is the struct's member initializer; the rule "
        "is what an error message says after \"must be\"; \"paper\" is the equation or "
        "section of Zhao, Song & Ai (2025) the field comes from (empty: not in the paper).",
        "",
        "Each field is reachable by its dotted path: in `armctl.simulate` as "
        "`gains={\"safety\": {\"tau_max\": [50, 20]}}` or `gains={\"safety.tau_max\": "
        "[50, 20]}`, in a TOML scenario as a table per group (`[gains.safety]`, `[arm]`, "
        "`[nominal]`, ...), on the command line as `--set gains.safety.tau_max=50,20`, and "
        "in `armctl sweep` as a parameter `gains.r1` (numeric fields). A per-joint gain "
        "(kind per_joint: `r1`, `r2`, `kp`, `kd`; the default lists every joint) takes a "
        "number, set on every joint, or one number per joint: `gains={\"r1\": [20, 10]}`, "
        "`--set gains.r1=5` or `--set gains.r1=[20,10]`; a sweep of it varies the number on "
        "every joint.",
        "",
    ]
    body = [markdown_table(cls, title) for title, _group, cls in parameter_classes()]
    return "\n".join(head) + "\n" + "\n".join(body).rstrip() + "\n"


def main(argv=None) -> int:
    """``python -m armctl.schema --markdown``: prints docs/PARAMETERS.md."""
    import argparse

    p = argparse.ArgumentParser(prog="python -m armctl.schema",
                                description="The parameter schema of armctl.")
    p.add_argument("--markdown", action="store_true",
                   help="print docs/PARAMETERS.md (every field of every group)")
    args = p.parse_args(argv)
    if not args.markdown:
        p.print_help()
        return 2
    sys.stdout.write(markdown())
    return 0


if __name__ == "__main__":
    sys.exit(main())
