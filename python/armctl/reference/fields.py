"""The reference's own description of every parameter and settings field, and the validation
derived from it.

Each params/settings class of the reference declares its fields beside its definition with
:func:`real`, :func:`integer`, :func:`boolean`, :func:`enum`, :func:`vector`, :func:`matrix` or
:func:`group` (the counterpart of the C++ field lists).  Each declaration is a dataclass field
whose metadata holds a :class:`Spec`: unit, rule, bounds (a number or the name of a sibling
field), whether +-inf is accepted, the one-line meaning and the paper's equation.  From that
one description come

* :func:`check`: the validation of a whole object (every rule, including the cross-field ones
  such as ``a_max >= a_min``), with errors naming ``Class.path.field`` exactly as the compiled
  core does: ``"FVParams.safety.tau_max: must be > 0 (+inf allowed) (got ...)"``; a wrong type
  is a TypeError, a wrong shape or value a ValueError, and nothing is changed;
* :func:`table`: the machine-readable field table (the same keys as the core's ``__fields__``,
  built independently: this package never imports the compiled core).

The defaults of the table are those of a default-constructed object.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

_INF = math.inf
_META = "armctl"


@dataclass(frozen=True)
class Spec:
    """What one field accepts (the name comes from the dataclass field)."""

    kind: str  # "real" | "int" | "bool" | "enum" | "vector" | "matrix" | "group" | "per_joint"
    type: str  # Python type name, enum class name or group class name
    unit: str = "1"
    doc: str = ""
    equation: str = ""
    min: float | str | None = None
    max: float | str | None = None
    min_inclusive: bool = True
    max_inclusive: bool = True
    allow_inf: bool = False
    choices: tuple | None = None
    #: (2,) or (2, 2); a callable of the owning object for shapes that follow another field
    shape: Any = None
    group_cls: Any = None
    #: what a group accepts when wider than group_cls (a nominal model: any model object)
    accepts: Any = None
    #: an extra requirement: (text, predicate(value, obj) -> bool)
    extra: tuple | None = None
    settable: bool = True

    def rule(self) -> str:
        """The requirement in words, as the error message states it after "must be "."""
        if self.kind == "bool":
            return "a bool"
        if self.kind == "enum":
            return "one of " + ", ".join(repr(c) for c in self.choices or ())
        if self.kind == "group":
            return f"a {self.type}" + (f" {self.extra[0]}" if self.extra else "")
        parts = ["an int"] if self.kind == "int" else [] if self.allow_inf else ["finite"]
        for bound, lower in ((self.min, True), (self.max, False)):
            if bound is None or (self.allow_inf and bound == (-_INF if lower else _INF)
                                 and (self.min_inclusive if lower else self.max_inclusive)):
                continue  # an open end that every value meets
            inclusive = self.min_inclusive if lower else self.max_inclusive
            op = (">=" if inclusive else ">") if lower else ("<=" if inclusive else "<")
            parts.append(f"{op} {_fmt(bound)}")
            if isinstance(bound, str) and self.allow_inf:
                parts.append("> -inf" if lower else "< +inf")
        if self.extra is not None:
            parts.append(self.extra[0])
        text = " and ".join(parts) if parts else "a real number"
        return text + (" (infinite values allowed)" if self.allow_inf else "")


def _fmt(bound) -> str:
    return bound if isinstance(bound, str) else f"{bound:g}"


def _field(default, spec: Spec):
    meta = {_META: spec}
    if callable(default):
        return dataclasses.field(default_factory=default, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def real(default: float, unit: str, doc: str, equation: str = "", **bounds):
    """A real scalar; ``bounds``: min, max, min_inclusive, max_inclusive, allow_inf, extra."""
    return _field(default, Spec("real", "float", unit, doc, equation, **bounds))


def integer(default: int, unit: str, doc: str, equation: str = "", **bounds):
    """An integer scalar (not a bool)."""
    return _field(default, Spec("int", "int", unit, doc, equation, **bounds))


def boolean(default: bool, doc: str, equation: str = ""):
    """A bool."""
    return _field(default, Spec("bool", "bool", "", doc, equation))


def enum(default: str, type_name: str, choices: tuple, doc: str, equation: str = ""):
    """An enumeration, given by its member name (a str)."""
    return _field(default, Spec("enum", type_name, "", doc, equation, choices=choices))


def vector(default: Callable, unit: str, doc: str, equation: str = "", shape=(2,), **bounds):
    """A real vector (elementwise bounds), stored as a read-only float array."""
    return _field(default, Spec("vector", "ndarray", unit, doc, equation, shape=shape, **bounds))


def matrix(default: Callable, unit: str, doc: str, equation: str = "", shape=(2, 2), **bounds):
    """A real matrix (elementwise bounds), stored as a read-only float array."""
    return _field(default, Spec("matrix", "ndarray", unit, doc, equation, shape=shape, **bounds))


def _joint_count(obj) -> int:
    """n of the object's nominal model (2, the paper's arm, while it has none)."""
    dof = getattr(getattr(obj, "nominal", None), "dof", 2)
    return dof if isinstance(dof, int) and dof >= 1 else 2


def per_joint(default: float, unit: str, doc: str, equation: str = "", **bounds):
    """A per-joint (diagonal) gain: a real (the same on every joint, kept as a float) or a
    sequence of n = nominal.dof entries (kept as a read-only float array); each entry is
    checked against the bounds, a bad one named ``path[i]`` (all equal: ``path``)."""
    return _field(default, Spec("per_joint", "ndarray", unit, doc, equation,
                                shape=lambda obj: (_joint_count(obj),), **bounds))


def as_diagonal(gain, n: int) -> np.ndarray:
    """A per-joint gain as its diagonal, shape (n,) (a real: every joint)."""
    return np.broadcast_to(np.asarray(gain, dtype=float), (n,))


def group(default: Callable, cls, doc: str, equation: str = "", extra=None, accepts=None):
    """A nested params object of class ``cls`` (validated by its own fields); ``accepts``: a
    wider class (or ``isinstance`` target) the value may have instead (a nominal model)."""
    return _field(default, Spec("group", cls.__name__, "", doc, equation, group_cls=cls,
                                extra=extra, accepts=accepts))


def joints(names: tuple, square: bool = False) -> Callable:
    """A shape rule for the joint fields ``names`` of one object: (n,) or (n, n) with n the
    length most of them have (a non-empty vector, or the rows of a square matrix), ties to 2
    (the paper's arm), then to the earliest field; so the one field of a different length is
    the one refused, and the joint count follows the object (2 by default)."""
    def shape(obj) -> tuple:
        lengths = []
        for name in names:
            try:
                s = np.shape(getattr(obj, name, None))
            except ValueError:  # a ragged sequence
                continue
            if len(s) in (1, 2) and s[0] >= 1 and (len(s) == 1 or s[0] == s[1]):
                lengths.append(s[0])
        n = 2
        if lengths:
            top = max(lengths.count(v) for v in lengths)
            best = [v for v in lengths if lengths.count(v) == top]
            n = 2 if 2 in best else best[0]
        return (n, n) if square else (n,)
    return shape


def specs(cls) -> list[tuple[str, Spec]]:
    """(name, spec) of every described field of a params class, in definition order."""
    return [(f.name, f.metadata[_META]) for f in dataclasses.fields(cls) if _META in f.metadata]


# ----------------------------------------------------------------------------------------
# validation
# ----------------------------------------------------------------------------------------


def _is_real_scalar(v) -> bool:
    return isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(
        v, (bool, np.bool_))


def _bound(bound, obj, normalised: dict):
    """A bound's value: a number, or the (already checked) value of a sibling field."""
    if isinstance(bound, str):
        return normalised[bound] if bound in normalised else getattr(obj, bound)
    return bound


def _check_value(path: str, name: str, spec: Spec, value, obj, normalised: dict):
    """The normalised value of one field, or TypeError/ValueError starting with ``path``."""
    bad = f"{path}: must be {spec.rule()}"
    if spec.kind == "group":
        if not isinstance(value, spec.group_cls if spec.accepts is None else spec.accepts):
            raise TypeError(f"{bad} (got {type(value).__name__})")
        if dataclasses.is_dataclass(value):
            check(value, path)
        if spec.extra is not None and not spec.extra[1](value, obj):
            raise ValueError(f"{bad} (got {value!r})")
        return value
    if spec.kind == "bool":
        if not isinstance(value, (bool, np.bool_)):
            raise TypeError(f"{bad} (got {type(value).__name__})")
        return bool(value)
    if spec.kind == "enum":
        if not isinstance(value, str):
            raise TypeError(f"{bad} (got {type(value).__name__})")
        if value not in (spec.choices or ()):
            raise ValueError(f"{bad} (got {value!r})")
        return value
    scalar_gain = spec.kind == "per_joint" and _is_real_scalar(value)
    if scalar_gain:
        arr = np.array(float(value))
    elif spec.kind in ("real", "int"):
        if not _is_real_scalar(value) or (spec.kind == "int" and not isinstance(
                value, (int, np.integer))):
            raise TypeError(f"{bad} (got {type(value).__name__})")
        arr = np.array(float(value) if spec.kind == "real" else int(value))
    else:
        arr = np.asarray(value)
        if arr.dtype.kind not in "fiu":
            raise TypeError(f"{bad} (got dtype {arr.dtype})")
        arr = np.array(arr, dtype=float)  # a copy: the caller's array is not aliased
        shape = spec.shape(obj) if callable(spec.shape) else spec.shape
        if arr.shape != tuple(shape):
            raise ValueError(f"{path}: must have shape {tuple(shape)} (got {arr.shape})")
    ok = ~np.isnan(arr) if spec.allow_inf else np.isfinite(arr)
    for bound, lower in ((spec.min, True), (spec.max, False)):
        if bound is None:
            continue
        b = _bound(bound, obj, normalised)
        inclusive = spec.min_inclusive if lower else spec.max_inclusive
        if lower:
            ok &= (arr >= b) if inclusive else (arr > b)
        else:
            ok &= (arr <= b) if inclusive else (arr < b)
        if isinstance(bound, str):  # an interval that accepts nothing is refused too
            ok &= (arr > -_INF) if lower else (arr < _INF)
    if spec.extra is not None:
        ok &= bool(spec.extra[1](arr, obj))
    if not np.all(ok):
        if spec.kind == "per_joint" and arr.ndim == 1 and not np.all(arr == arr[0]) and not (
                np.all(np.isnan(arr))):
            i = int(np.flatnonzero(~ok)[0])  # the first bad joint, named as in the core
            raise ValueError(f"{path}[{i}]: must be {spec.rule()} (got {float(arr[i])!r})")
        shown = value if spec.kind in ("real", "int") or scalar_gain else arr.tolist()
        raise ValueError(f"{bad} (got {shown!r})")
    if spec.kind == "real" or scalar_gain:
        return float(arr)
    if spec.kind == "int":
        return int(arr)
    arr.setflags(write=False)
    return arr


def check(obj, prefix: str | None = None) -> dict:
    """Validate every field of ``obj`` as one object; returns ``{name: normalised value}``.

    Raises TypeError (wrong type) or ValueError (wrong shape or value) whose message starts
    with the dotted path of the first bad field (``prefix`` defaults to the class name)."""
    prefix = type(obj).__name__ if prefix is None else prefix
    normalised: dict = {}
    for name, spec in specs(type(obj)):
        normalised[name] = _check_value(f"{prefix}.{name}", name, spec, getattr(obj, name),
                                        obj, normalised)
    return normalised


def apply(obj) -> None:
    """Validate ``obj`` and store the normalised values (used by ``__post_init__``)."""
    for name, value in check(obj).items():
        object.__setattr__(obj, name, value)


class Validated:
    """Mixin of the mutable params classes: an assignment is validated with the whole object
    (so the object is never left invalid) and refused, changing nothing, when it breaks a rule;
    names that are not fields are refused too."""

    def __post_init__(self) -> None:
        self._prepare()
        apply(self)
        object.__setattr__(self, "_armctl_ready", True)

    def _prepare(self) -> None:
        """Hook run before the first validation (e.g. a default that follows another field)."""

    def __setattr__(self, name: str, value) -> None:
        if not self.__dict__.get("_armctl_ready", False):
            object.__setattr__(self, name, value)
            return
        if name not in self.__dataclass_fields__:  # type: ignore[attr-defined]
            raise AttributeError(f"{type(self).__name__} has no field {name!r}")
        old = self.__dict__[name]
        object.__setattr__(self, name, value)
        try:
            values = check(self)
        except (TypeError, ValueError):
            object.__setattr__(self, name, old)
            raise
        for k, v in values.items():
            object.__setattr__(self, k, v)

    def validate(self) -> None:
        """Raise naming the first invalid field (the object cannot normally become invalid)."""
        check(self)


def _plain(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple):
        return list(value)
    return value


def table(cls, instance=None) -> tuple[dict, ...]:
    """The field table of ``cls`` with the keys of the core's ``__fields__`` (name, kind, type,
    default, shape, unit, rule, min, max, min_inclusive, max_inclusive, allow_inf, choices, doc,
    equation, settable); defaults from ``instance`` (default: ``cls()``)."""
    obj = cls() if instance is None else instance
    rows = []
    for name, spec in specs(cls):
        value = getattr(obj, name)
        array = spec.kind in ("vector", "matrix", "per_joint")
        if spec.kind == "per_joint":  # the diagonal (n,), as the core reads it
            value = as_diagonal(value, spec.shape(obj)[0])
        rows.append({
            "name": name, "kind": spec.kind, "type": spec.type,
            "default": None if spec.kind == "group" else _plain(value),
            "shape": tuple(np.shape(value)) if array else None,
            "unit": spec.unit, "rule": spec.rule(),
            "min": spec.min, "max": spec.max,
            "min_inclusive": spec.min_inclusive, "max_inclusive": spec.max_inclusive,
            "allow_inf": spec.allow_inf,
            "choices": list(spec.choices) if spec.choices else None,
            "doc": spec.doc, "equation": spec.equation, "settable": spec.settable,
        })
    return tuple(rows)


# ----------------------------------------------------------------------------------------
# small array helpers of the step functions (measurements, not parameters)
# ----------------------------------------------------------------------------------------


def _real(name: str, value) -> np.ndarray:
    """``value`` as a float array; TypeError naming ``name`` unless its entries are real
    numbers (float or integer: not bool, complex, str or object)."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"{name} must be a real (float) array, got dtype {arr.dtype}")
    return arr.astype(float, copy=False)


def _scalar(name: str, value) -> float:
    """``value`` as a float (NaN/Inf allowed; the callers check them); TypeError naming
    ``name`` unless it is a real number (not bool, complex, str or an array)."""
    if not _is_real_scalar(value):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__}")
    return float(value)


def _vec2(name: str, value) -> np.ndarray:
    """Return ``value`` as a float array of shape (2,) (ValueError otherwise; TypeError for a
    non-real dtype); NaN/Inf allowed (the safety check looks at them)."""
    arr = _real(name, value)
    if arr.shape != (2,):
        raise ValueError(f"{name} must have shape (2,), got {arr.shape}")
    return arr


def _as_array(name: str, value, shape: tuple[int, ...]) -> np.ndarray:
    """Return ``value`` as a read-only finite float array of the given shape (ValueError
    otherwise)."""
    arr = np.array(_real(name, value), dtype=float)  # a copy: the caller's array is not aliased
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr!r}")
    arr.setflags(write=False)
    return arr


def _require_positive(name: str, value) -> None:
    """Raise ValueError naming ``name`` unless ``value`` is a finite number > 0 (not a bool)."""
    if not (_is_real_scalar(value) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite positive number, got {value!r}")


# ----------------------------------------------------------------------------------------
# dotted paths ("safety.tau_max", "nominal.m1")
# ----------------------------------------------------------------------------------------


def flat(cls, prefix: str = "") -> list[tuple[str, Spec]]:
    """(dotted path, spec) of every field of ``cls``, nested params groups expanded (the
    network stays one group field)."""
    out = []
    for name, spec in specs(cls):
        path = f"{prefix}{name}"
        if spec.kind == "group" and dataclasses.is_dataclass(spec.group_cls):
            out += flat(spec.group_cls, path + ".")
        else:
            out.append((path, spec))
    return out


def get_path(obj, path: str):
    """The value at a dotted path."""
    for name in path.split("."):
        obj = getattr(obj, name)
    return obj


def set_path(obj, path: str, value) -> None:
    """Set the field at a dotted path, validated with the whole object; a frozen group
    (``nominal``) is replaced by a copy.  On a bad value the error names the full path from
    ``obj`` (``"FVParams.safety.tau_max: ..."``) and nothing changes."""
    head, _, leaf = path.rpartition(".")
    target = get_path(obj, head) if head else obj
    try:
        if dataclasses.is_dataclass(target) and target.__dataclass_params__.frozen:
            value = dataclasses.replace(target, **{leaf: value})
            head, _, leaf = head.rpartition(".")
            target = get_path(obj, head) if head else obj
        setattr(target, leaf, value)
    except (TypeError, ValueError) as err:
        text = str(err)
        _, sep, rest = text.partition(": ")
        raise type(err)(f"{type(obj).__name__}.{path}: {rest if sep else text}") from err
