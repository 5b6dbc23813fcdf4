"""Scenario files: one closed loop described in TOML, with the same keys as ``armctl simulate``.

A scenario is a flat table (plus an optional ``[gains]`` table)::

    controller = "fv"            # backstepping | fv | zero
    implementation = "core"      # core | reference
    rate = 10000.0               # control rate in Hz (or dt = 1e-4; not both)
    duration = 20.0              # s
    known_fraction = 0.6         # fraction of M, C, G the controller knows (sec. 4)
    omega0 = [1.0, 1.0]          # exosystem state ω(0) (the paper is silent; docs/DESIGN.md)
    q0 = [0.3, 0.7]              # rad (sec. 4.1)
    qd0 = [0.0, 0.0]             # rad/s (sec. 4.1)
    nodes = 7                    # RBF node count N
    width = 2.0                  # RBF width b (DESIGN.md defaults)
    substeps = 4                 # RK4 steps per control period

    [gains]
    r1 = 10.0
    beta = 10.0

Every value is checked here, so a bad file fails with :class:`ScenarioError` naming the field,
before anything runs. :func:`to_simulate_kwargs` maps a scenario onto :func:`armctl.simulate`.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    import tomli as tomllib

from armctl.simulation import CONTROLLERS, DEFAULT_GAINS, IMPLEMENTATIONS


class ScenarioError(ValueError):
    """A scenario (file or options) that cannot run; the message names the field."""


#: The scenario keys, their defaults and a one-line description (also the ``--help`` text).
#: ``dt`` has no default of its own: it is ``1 / rate``.
DEFAULTS: dict[str, Any] = {
    "controller": "backstepping",
    "implementation": "core",
    "rate": 1000.0,
    "duration": 20.0,
    "known_fraction": 0.6,
    "omega0": [1.0, 1.0],
    "q0": [0.3, 0.7],
    "qd0": [0.0, 0.0],
    "nodes": 7,
    "width": 2.0,
    "substeps": 4,
    "hardened": False,
}

DESCRIPTIONS: dict[str, str] = {
    "controller": "backstepping (sec. 3.1), fv (sec. 3.2), zero (tau = 0) or a baseline "
                  "(pd, computed_torque; not in the paper)",
    "implementation": "core (compiled C++) or reference (NumPy)",
    "rate": "control rate in Hz; dt = 1/rate (give rate or dt, not both)",
    "dt": "control period in s (alternative to rate)",
    "duration": "simulated time in s",
    "known_fraction": "fraction of M, C, G the controller knows (sec. 4: 0.6)",
    "omega0": "exosystem state omega(0), two numbers (paper silent; docs/DESIGN.md)",
    "q0": "initial joint angles in rad, two numbers (sec. 4.1)",
    "qd0": "initial joint velocities in rad/s, two numbers (sec. 4.1)",
    "nodes": "RBF node count N",
    "width": "RBF Gaussian width b of every node (paper silent; docs/DESIGN.md)",
    "substeps": "RK4 steps of the plant per control period",
    "hardened": "FV only: the 1 kHz-safe preset FVParams.hardened(dt) (docs/REALTIME.md)",
}

KEYS = (*DEFAULTS, "dt", "gains")


def _number(key: str, value: Any, *, positive: bool = False, integer: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(f"{key}: expected a number, got {value!r}")
    if integer and (not float(value).is_integer()):
        raise ScenarioError(f"{key}: expected an integer, got {value!r}")
    if not math.isfinite(value):
        raise ScenarioError(f"{key}: must be finite, got {value!r}")
    if positive and value <= 0:
        raise ScenarioError(f"{key}: must be > 0, got {value!r}")
    return int(value) if integer else float(value)


def _pair(key: str, value: Any) -> list[float]:
    if isinstance(value, str) or not hasattr(value, "__len__") or len(value) != 2:
        raise ScenarioError(f"{key}: expected two numbers, got {value!r}")
    return [_number(f"{key}[{i}]", v) for i, v in enumerate(value)]


def _choice(key: str, value: Any, allowed) -> str:
    if value not in allowed:
        raise ScenarioError(f"{key}: expected one of {', '.join(allowed)}, got {value!r}")
    return value


def validate(raw: dict[str, Any]) -> dict[str, Any]:
    """Checks a scenario table and fills in defaults; returns a new, complete scenario.

    The result has every key of :data:`DEFAULTS` plus ``dt`` (s) and ``gains`` (a dict of
    overrides of :data:`armctl.simulation.DEFAULT_GAINS` for the controller).
    """
    unknown = [k for k in raw if k not in KEYS]
    if unknown:
        raise ScenarioError(f"{unknown[0]}: unknown key (known: {', '.join(KEYS)})")
    sc = dict(DEFAULTS)
    sc.update({k: v for k, v in raw.items() if v is not None})
    out: dict[str, Any] = {}
    out["controller"] = _choice("controller", sc["controller"], CONTROLLERS)
    out["implementation"] = _choice("implementation", sc["implementation"], IMPLEMENTATIONS)
    if raw.get("dt") is not None and raw.get("rate") is not None:
        raise ScenarioError("dt: give either dt or rate, not both")
    if raw.get("dt") is not None:
        out["dt"] = _number("dt", raw["dt"], positive=True)
        out["rate"] = 1.0 / out["dt"]
    else:
        out["rate"] = _number("rate", sc["rate"], positive=True)
        out["dt"] = 1.0 / out["rate"]
    out["duration"] = _number("duration", sc["duration"], positive=True)
    if out["duration"] < out["dt"]:
        raise ScenarioError(f"duration: {out['duration']} s is shorter than dt = {out['dt']} s")
    out["known_fraction"] = _number("known_fraction", sc["known_fraction"])
    if not 0.0 <= out["known_fraction"] <= 1.0:
        raise ScenarioError(f"known_fraction: must be in [0, 1], got {out['known_fraction']}")
    for key in ("omega0", "q0", "qd0"):
        out[key] = _pair(key, sc[key])
    out["nodes"] = _number("nodes", sc["nodes"], positive=True, integer=True)
    out["width"] = _number("width", sc["width"], positive=True)
    out["substeps"] = _number("substeps", sc["substeps"], positive=True, integer=True)
    if not isinstance(sc["hardened"], bool):
        raise ScenarioError(f"hardened: expected true or false, got {sc['hardened']!r}")
    if sc["hardened"] and out["controller"] != "fv":
        raise ScenarioError(f"hardened: only the fv controller has a hardened preset, "
                            f"not {out['controller']}")
    out["hardened"] = sc["hardened"]
    gains = sc.get("gains") or {}
    if not isinstance(gains, dict):
        raise ScenarioError(f"gains: expected a table of name = value, got {gains!r}")
    known = DEFAULT_GAINS[out["controller"]]
    checked: dict[str, Any] = {}
    for name, value in gains.items():
        if name not in known:
            raise ScenarioError(
                f"gains.{name}: unknown gain for {out['controller']} "
                f"(known: {', '.join(known) or 'none'})")
        default = known[name]
        if name == "adaptive_law":
            checked[name] = _choice("gains.adaptive_law", value, ("consistent", "printed"))
        elif isinstance(default, bool):
            if not isinstance(value, bool):
                raise ScenarioError(f"gains.{name}: expected true or false, got {value!r}")
            checked[name] = value
        elif isinstance(default, str):
            if not isinstance(value, str):
                raise ScenarioError(f"gains.{name}: expected a string, got {value!r}")
            checked[name] = value
        else:
            checked[name] = _number(f"gains.{name}", value)
    out["gains"] = checked
    return out


def load(path: str | Path) -> dict[str, Any]:
    """Reads a TOML scenario file; returns its raw table (validate it with :func:`validate`)."""
    path = Path(path)
    try:
        with path.open("rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such scenario file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML ({exc})") from None
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read ({exc.strerror})") from None
    unknown = [k for k in data if k not in KEYS]
    if unknown:
        raise ScenarioError(f"{path}: {unknown[0]}: unknown key (known: {', '.join(KEYS)})")
    return data


def to_simulate_kwargs(sc: dict[str, Any]) -> dict[str, Any]:
    """Maps a validated scenario onto the keyword arguments of :func:`armctl.simulate`."""
    return {
        "controller": sc["controller"],
        "implementation": sc["implementation"],
        "n_nodes": sc["nodes"],
        "gains": dict(sc["gains"]),
        "known_fraction": sc["known_fraction"],
        "disturbance": {"omega0": list(sc["omega0"])},
        "dt": sc["dt"],
        "substeps": sc["substeps"],
        "duration": sc["duration"],
        "q0": tuple(sc["q0"]),
        "qd0": tuple(sc["qd0"]),
        "width": sc["width"],
        "hardened": sc["hardened"],
    }
