"""Field overrides of a parameter group, as ``armctl.simulate``, scenarios, ``--set`` and
sweeps give them, checked against the schema (:mod:`armctl.schema`) and applied to both
implementations.

One form, two spellings: a group's overrides are ``{path: value}`` where ``path`` is a field's
dotted path in the group (``"r1"``, ``"safety.tau_max"``); a nested table
``{"safety": {"tau_max": [...]}}`` means the same and is flattened first. Every value is checked
for its field's type and shape before anything is built; the ranges are checked when the
object is built, as a whole (the keyword constructor of the binding, the dataclass of the
reference), so the order of the overrides never matters.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from armctl import schema


def flatten(group: str, overrides) -> dict:
    """``{path: value}`` of nested tables and/or dotted keys; TypeError when not a table."""
    if overrides is None:
        return {}
    if not isinstance(overrides, Mapping):
        raise TypeError(f"{group}: expected a dict of field = value, got "
                        f"{type(overrides).__name__} {overrides!r}")
    out: dict = {}
    stack = [("", overrides)]
    while stack:
        prefix, table = stack.pop()
        for key, value in table.items():
            if not isinstance(key, str) or not key:
                raise TypeError(f"{group}: field names are strings, got {key!r}")
            path = prefix + key
            if isinstance(value, Mapping):
                stack.append((path + ".", value))
            elif path in out:
                raise ValueError(f"{group}.{path}: given twice")
            else:
                out[path] = value
    return out


def check(group: str, overrides, fmap: dict, exclude=()) -> dict:
    """The overrides of ``group`` flattened and checked against ``fmap`` (path -> Field):
    an unknown, read-only or excluded path, a wrong type or shape is an error naming
    ``group.path``; returns ``{path: plain value}`` in the schema's order."""
    flat = flatten(group, overrides)
    known = [p for p, f in fmap.items() if f.settable and p.split(".")[0] not in exclude]
    out = {}
    for path, value in flat.items():
        f = fmap.get(path)
        if f is None or path not in known:
            why = "read-only field" if f is not None and not f.settable else "unknown field"
            if f is not None and path.split(".")[0] in exclude:
                why = f"set through its own argument ({path.split('.')[0]}=)"
            raise ValueError(f"{group}.{path}: {why} (known: {', '.join(known) or 'none'})")
        out[path] = schema.check(f, value, name=f"{group}.{path}")
    return {p: out[p] for p in fmap if p in out}


def _split(values: dict) -> tuple[dict, dict]:
    top, nested = {}, {}
    for path, v in values.items():
        head, dot, rest = path.partition(".")
        if dot:
            nested.setdefault(head, {})[rest] = v
        else:
            top[path] = v
    return top, nested


def build_core(cls, values: dict, base=None, where: str = ""):
    """A bound params object of ``cls`` made by its keyword constructor (validated as a
    whole): the fields of ``base`` (default: the defaults), then ``values`` (``{path:
    value}``); nested groups built the same way from the base's group. Enum values are member
    names. Errors name ``where`` + the path."""
    top, nested = _split(values)
    raw = {d["name"]: d for d in schema.raw_fields(cls)}
    kw = {}
    model = base if base is not None else cls()  # its values' classes (enums, groups)
    if base is not None:
        kw.update({n: getattr(base, n) for n, d in raw.items() if d["settable"]})
    for name, v in top.items():
        if raw[name]["kind"] == "enum":
            v = getattr(type(getattr(model, name)), v)
        kw[name] = v
    for name, sub in nested.items():
        group = getattr(model, name)
        kw[name] = build_core(type(group), sub, group if base is not None else None,
                              f"{where}{name}.")
    try:
        return cls(**kw)
    except (TypeError, ValueError) as exc:
        raise type(exc)(_named(str(exc), where)) from None


def _named(message: str, where: str) -> str:
    """A binding's "<Class>.<path>: ..." message as "<where><path>: ..."."""
    head, sep, rest = message.partition(": ")
    if sep and " " not in head and "." in head:
        return f"{where}{head.split('.', 1)[1]}: {rest}"
    return f"{where.rstrip('.')}: {message}" if where else message


def reference_kwargs(cls, values: dict, fixed: dict | None = None, base=None) -> dict:
    """The keyword arguments of a reference dataclass ``cls``: ``fixed`` (objects such as the
    nominal model or the network), the top-level ``values`` and each nested group built whole
    from its current value (of ``base``, else the default) with its overrides."""
    top, nested = _split(values)
    kw = dict(fixed or {})
    for name, v in top.items():
        kw[name] = np.asarray(v, dtype=float) if isinstance(v, list) else v
    for name, sub in nested.items():
        current = getattr(base, name) if base is not None else _default_of(cls, name)
        kw[name] = build_reference(type(current), sub, current)
    return kw


def build_reference(cls, values: dict, base=None, fixed: dict | None = None):
    """A reference dataclass of ``cls``: ``base`` (default: the defaults) with ``values``
    (``{path: value}``) and ``fixed`` replaced, validated as a whole."""
    kw = reference_kwargs(cls, values, fixed, base)
    return dataclasses.replace(base, **kw) if base is not None else cls(**kw)


def _default_of(cls, name: str):
    for f in dataclasses.fields(cls):
        if f.name == name:
            if f.default_factory is not dataclasses.MISSING:
                return f.default_factory()
            return f.default
    raise ValueError(f"{cls.__name__}.{name}: no such group")
