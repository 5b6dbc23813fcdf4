"""Scenario files: one closed loop described in TOML, with the same keys as ``armctl simulate``.

A scenario is a flat table (plus an optional ``[gains]`` table)::

    controller = "fv"            # backstepping | fv | zero
    implementation = "core"      # core | reference
    rate = 10000.0               # control rate in Hz (or dt = 1e-4; not both)
    duration = 20.0              # s
    known_fraction = 0.6         # fraction of M, C, G the controller knows (sec. 4)
    omega0 = [1.0, 1.0]          # exosystem state ω(0) (the paper gives none; our choice)
    q0 = [0.3, 0.7]              # rad (sec. 4.1)
    qd0 = [0.0, 0.0]             # rad/s (sec. 4.1)
    nodes = 7                    # RBF node count N
    width = 2.0                  # RBF width b (the paper gives none; our choice)
    substeps = 0                 # RK4 steps per control period (0: h <= 0.25 ms)

    [gains]                      # any field of the controller's params
    r1 = 10.0
    beta = 10.0

    [gains.safety]               # a nested group (or [safety]); dotted keys work too
    tau_max = [50.0, 20.0]

    [arm]                        # the plant (Table 1); [nominal]: the controller's model
    m1 = 2.5

    [disturbance]                # also [reference]; [settings] holds dt, duration, ...
    fd_frequency = 2.0

The fields of every table are those of docs/PARAMETERS.md; an unknown key is one error naming
``table.key``.

Every value is checked here, so a bad file fails with :class:`ScenarioError` naming the field,
before anything runs. :func:`to_simulate_kwargs` maps a scenario onto :func:`armctl.simulate`.

Nothing is coerced: an integer field (``nodes``, ``substeps``) takes a TOML integer only
(``7.9``, ``7.0`` and ``"7"`` are refused), ``hardened`` and boolean gains take ``true`` or
``false`` only, a number field takes an integer or a float (never a string or a boolean).

Files are read by :func:`read_toml_file` (also used for study files): at most
:data:`MAX_FILE_BYTES` bytes, tables and arrays nested at most :data:`MAX_DEPTH` deep, UTF-8
text; anything else is one :class:`ScenarioError` naming the file.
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

from armctl import _limits, schema
from armctl.simulation import CONTROLLERS, IMPLEMENTATIONS
from armctl.simulation import MAX_NODES as _simulation_MAX_NODES


class ScenarioError(ValueError):
    """A scenario (file or options) that cannot run; the message names the field."""


#: Largest scenario or study file read (bytes): the real ones are a few hundred bytes.
MAX_FILE_BYTES = 1 << 20
#: Deepest nesting of tables and arrays accepted in a scenario or study file (the deepest
#: real one, ``[gains.fv]`` or ``{low, high, num}`` under ``[parameters]``, is 3).
MAX_DEPTH = 8


def _depth(value: Any) -> int:
    """Nesting depth of a parsed TOML value (a scalar is 0), without recursion."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, dict):
            children = v.values()
        elif isinstance(v, list):
            children = v
        else:
            continue
        d += 1
        deepest = max(deepest, d)
        if deepest > MAX_DEPTH:
            return deepest
        stack.extend((c, d) for c in children)
    return deepest


def read_toml_file(path: str | Path, what: str = "scenario") -> dict[str, Any]:
    """The table of a TOML file, or :class:`ScenarioError` naming the file: missing,
    unreadable, larger than :data:`MAX_FILE_BYTES`, not UTF-8, not TOML, or nested deeper
    than :data:`MAX_DEPTH` (a deeply nested array is refused, never a ``RecursionError``)."""
    path = Path(path)
    try:
        with path.open("rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such {what} file") from None
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read the {what} file "
                            f"({exc.strerror or exc})") from None
    if len(data) > MAX_FILE_BYTES:
        raise ScenarioError(f"{path}: {what} file larger than {MAX_FILE_BYTES} bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise ScenarioError(f"{path}: not a TOML {what} file (not UTF-8 text)") from None
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML ({exc})") from None
    except RecursionError:
        raise ScenarioError(f"{path}: tables or arrays nested deeper than {MAX_DEPTH} "
                            "levels") from None
    if _depth(table) > MAX_DEPTH:
        raise ScenarioError(f"{path}: tables or arrays nested deeper than {MAX_DEPTH} levels")
    return table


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
    "substeps": 0,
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
    "substeps": "RK4 steps of the plant per control period; 0: from the rate, the fewest "
                "with dt/substeps <= 0.25 ms (docs/INTEGRATOR.md)",
    "hardened": "FV only: the 1 kHz-safe preset FVParams.hardened(dt) (docs/REALTIME.md)",
}

#: The parameter groups a scenario takes as tables, each the argument of
#: :func:`armctl.simulate` of the same name (docs/PARAMETERS.md lists their fields). A table
#: named after a group of the controller's params (``[safety]``, ``[observer]``) means
#: ``[gains.safety]``...; ``[settings]`` holds run settings (``dt``, ``duration``, ...).
GROUPS = ("gains", "arm", "nominal", "disturbance", "reference")
KEYS = (*DEFAULTS, "dt", *GROUPS, "settings", "robot")
#: The keys of a ``[robot]`` table: ``name`` (a packaged robot) or ``urdf`` (a file, relative to
#: the scenario file), and ``locked_joints``, ``joints``, ``armature``, ``payload``, ``plant``,
#: ``damping``, ``frictionloss`` (MuJoCo's plant only).
ROBOT_KEYS = ("name", "urdf", "locked_joints", "joints", "armature", "payload", "plant",
              "damping", "frictionloss")

#: Upper limits of the integer fields and of the run length, checked here so a bad value is
#: refused before anything is allocated: the same caps as the compiled core and the reference
#: (armctl._limits: ``MAX_PERIODS`` on duration / dt, ``MAX_SUBSTEPS`` RK4 steps per period);
#: ``MAX_NODES`` bounds the reference's network (the core has its own list).
MAX_PERIODS = _limits.MAX_PERIODS
MAX_SUBSTEPS = _limits.MAX_SUBSTEPS
MAX_NODES = _simulation_MAX_NODES


def memory_budget() -> float:
    """Bytes a run's outputs may use: the budget of both implementations
    (:func:`armctl._limits.memory_budget`: ARMCTL_MEMORY_BUDGET, else 2 GiB)."""
    return _limits.memory_budget()


def check_memory(duration: float, dt: float, key: str = "duration",
                 controller: str | None = None) -> None:
    """ScenarioError naming ``key`` when a run of ``duration`` s at period ``dt`` would need
    more memory for its outputs than :func:`memory_budget` — the same estimate the core and
    the reference refuse with (t, nine 2-vectors and the controller's internals in float64;
    the largest controller's internals when ``controller`` is None) — so it is refused before
    anything is allocated."""
    internals = _limits.INTERNALS.get(controller, max(_limits.INTERNALS.values()))
    need = (round(duration / dt) + 1) * (1 + 18 + internals) * 8.0
    try:
        budget = memory_budget()
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None
    if need > budget:
        raise ScenarioError(
            f"{key}: {duration:g} s at {1 / dt:g} Hz ({duration / dt:.3g} control periods) "
            f"needs about {_limits.format_bytes(need)} of memory for its outputs, above the "
            f"memory budget of {_limits.format_bytes(budget)} (ARMCTL_MEMORY_BUDGET); shorten "
            "the run or lower the rate")


def _number(key: str, value: Any, *, positive: bool = False, integer: bool = False) -> float:
    """A finite number (an integer when ``integer``), by the rules of :mod:`armctl.schema`;
    :class:`ScenarioError` naming ``key``."""
    try:
        out = schema.integer(key, value) if integer else schema.real(key, value)
        if integer and not math.isfinite(float(out)):
            raise ValueError(f"{key}: must be finite, got {value!r}")
    except OverflowError:
        raise ScenarioError(f"{key}: must be finite, got {value!r}") from None
    except (TypeError, ValueError) as exc:
        raise ScenarioError(str(exc)) from None
    if positive and out <= 0:
        raise ScenarioError(f"{key}: must be > 0, got {value!r}")
    return out


def _pair(key: str, value: Any) -> list[float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ScenarioError(f"{key}: expected two numbers, got {value!r}")
    return [_number(f"{key}[{i}]", v) for i, v in enumerate(value)]


def _choice(key: str, value: Any, allowed) -> str:
    if not isinstance(value, str) or value not in allowed:
        raise ScenarioError(f"{key}: expected one of {', '.join(allowed)}, got {value!r}")
    return value


def validate(raw: dict[str, Any]) -> dict[str, Any]:
    """Checks a scenario table and fills in defaults; returns a new, complete scenario.

    The result has every key of :data:`DEFAULTS` plus ``dt`` (s) and ``gains`` (a dict of
    overrides of :func:`armctl.simulation.default_gains` for the controller).
    """
    if not isinstance(raw, dict):
        raise ScenarioError(f"scenario: expected a table of key = value, got {raw!r}")
    raw = _merged_tables(raw)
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
        if out["dt"] < 1e-300:  # 1/dt would overflow; the period cap refuses it anyway
            raise ScenarioError(f"dt: must be >= 1e-300 s, got {out['dt']!r}")
        out["rate"] = 1.0 / out["dt"]
    else:
        out["rate"] = _number("rate", sc["rate"], positive=True)
        if out["rate"] > 1e300:
            raise ScenarioError(f"rate: must be <= 1e300 Hz, got {out['rate']!r}")
        out["dt"] = 1.0 / out["rate"]
    out["duration"] = _number("duration", sc["duration"], positive=True)
    if out["duration"] < out["dt"]:
        raise ScenarioError(f"duration: {out['duration']} s is shorter than dt = {out['dt']} s")
    out["known_fraction"] = _number("known_fraction", sc["known_fraction"])
    # > 0 as the nominal model requires (a zero-mass model), <= 1: a fraction of the arm
    if not 0.0 < out["known_fraction"] <= 1.0:
        raise ScenarioError(f"known_fraction: must be in (0, 1], got {out['known_fraction']}")
    for key in ("omega0", "q0", "qd0"):  # a robot's: n values each, checked with the robot
        out[key] = _pair(key, sc[key]) if raw.get("robot") is None else None
    out["nodes"] = _number("nodes", sc["nodes"], positive=True, integer=True)
    out["width"] = _number("width", sc["width"], positive=True)
    out["substeps"] = _number("substeps", sc["substeps"], integer=True)
    if out["substeps"] < 0:
        raise ScenarioError(f"substeps: must be >= 0 (0: from the rate), got {out['substeps']}")
    if out["substeps"] > MAX_SUBSTEPS:
        raise ScenarioError(f"substeps: at most {MAX_SUBSTEPS}, got {out['substeps']}")
    out["substeps"] = _limits.resolve_substeps(out["dt"], out["substeps"])  # the count run
    if out["nodes"] > MAX_NODES:
        raise ScenarioError(f"nodes: at most {MAX_NODES}, got {out['nodes']}")
    if out["duration"] / out["dt"] > MAX_PERIODS:
        raise ScenarioError(
            f"duration: {out['duration']:g} s at dt = {out['dt']:g} s is "
            f"{out['duration'] / out['dt']:.3g} control periods, more than the "
            f"{MAX_PERIODS:.0e} a run may have")
    if not isinstance(sc["hardened"], bool):
        raise ScenarioError(f"hardened: expected true or false, got {sc['hardened']!r}")
    if sc["hardened"] and out["controller"] != "fv":
        raise ScenarioError(f"hardened: only the fv controller has a hardened preset, "
                            f"not {out['controller']}")
    out["hardened"] = sc["hardened"]
    if raw.get("robot") is not None:
        return _robot_scenario(raw, out)
    out["gains"] = check_gains(out["controller"], sc.get("gains"))
    for group in GROUPS[1:]:
        out[group] = _check_group(group, sc.get(group), out["controller"])
    if "omega0" in out["disturbance"]:  # the exosystem's omega(0), in its group
        if raw.get("omega0") is not None:
            raise ScenarioError("disturbance.omega0: given twice (omega0 and "
                                "disturbance.omega0)")
        out["omega0"] = out["disturbance"].pop("omega0")
    return out


def _robot_scenario(raw: dict, out: dict) -> dict:
    """The rest of :func:`validate` for a scenario with a ``[robot]`` table: the robot (loaded
    to know its joint count n), its options, the gains and the disturbance checked against
    the n-joint params; ``q0``/``qd0`` only when given (n values each; default the
    trajectory's start and rest). ScenarioError naming ``robot.<key>`` or the field."""
    from armctl import robot_sim
    from armctl.robots import ROBOTS

    table = raw["robot"]
    if not isinstance(table, dict):
        raise ScenarioError(f"robot: expected a table ([robot] with name or urdf), got {table!r}")
    unknown = [k for k in table if k not in ROBOT_KEYS]
    if unknown:
        raise ScenarioError(f"robot.{unknown[0]}: unknown key (known: {', '.join(ROBOT_KEYS)})")
    if ("name" in table) == ("urdf" in table):
        raise ScenarioError("robot: give either name (one of " + ", ".join(ROBOTS) +
                            ") or urdf (a path), not both or neither")
    for key in ("arm", "nominal", "reference", "omega0"):
        if raw.get(key) is not None:
            raise ScenarioError(f"{key}: does not apply to a [robot] scenario (the plant is the "
                                "robot's URDF)")
    if "name" in table:
        name = table["name"]
        if not isinstance(name, str) or name not in ROBOTS:
            raise ScenarioError(f"robot.name: unknown robot {name!r}; known: {', '.join(ROBOTS)}")
        for key in ("locked_joints", "joints"):
            if key in table:
                raise ScenarioError(f"robot.{key}: applies to a robot given by urdf")
        spec: Any = name
    else:
        spec = {k: table[k] for k in ("urdf", "locked_joints", "joints") if k in table}
        if not isinstance(spec["urdf"], str):
            raise ScenarioError(f"robot.urdf: expected a path, got {spec['urdf']!r}")
    plant = _choice("robot.plant", table.get("plant", "armctl"), robot_sim.PLANTS)
    payload = table.get("payload", 0.0)
    if isinstance(payload, bool) or not isinstance(payload, (int, float)) or not (
            math.isfinite(payload) and payload >= 0):
        raise ScenarioError(f"robot.payload: must be a finite mass >= 0 kg, got {payload!r}")
    try:
        rob = robot_sim.resolve_robot(spec, table.get("armature"))
    except (TypeError, ValueError) as exc:
        text = str(exc)
        raise ScenarioError(text if text.startswith("robot") else f"robot.{text}") from None
    n = rob.n
    try:
        robot_sim.core_classes(out["controller"], n, out["nodes"])
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None
    friction = {}
    for key in robot_sim.PLANT_ONLY:
        try:
            friction[key] = robot_sim.plant_joint_values(f"robot.{key}", table.get(key, 0.0),
                                                         n, plant)
        except (TypeError, ValueError) as exc:
            raise ScenarioError(str(exc)) from None
    out["robot"] = {"robot": spec, "name": rob.name, "n": n, "plant": plant,
                    "payload": float(payload),
                    **{k: (None if k not in table else v.tolist()) for k, v in friction.items()},
                    "armature": None if table.get("armature") is None else
                    rob.armature.tolist()}
    from armctl import overrides

    try:
        out["gains"] = overrides.check("gains", raw.get("gains") or {},
                                       robot_sim.gain_fields(out["controller"], n, out["nodes"]))
        out["disturbance"] = overrides.check("disturbance", raw.get("disturbance") or {},
                                             robot_sim.group_fields("disturbance", n))
    except (TypeError, ValueError) as exc:
        raise ScenarioError(str(exc)) from None
    for key in ("q0", "qd0"):
        value = raw.get(key)
        if value is None:
            out[key] = None
            continue
        if not isinstance(value, list) or len(value) != n:
            raise ScenarioError(f"{key}: expected {n} numbers (the robot's joints), got "
                                f"{value!r}")
        out[key] = [_number(f"{key}[{i}]", v) for i, v in enumerate(value)]
    out["omega0"] = None
    return out


def _merged_tables(raw: dict) -> dict:
    """``raw`` with ``[settings]`` merged into the top level and a table named after a group
    of the controller's params (``[safety]``) moved under ``[gains]``."""
    raw = dict(raw)
    settings = raw.pop("settings", None)
    if settings is not None:
        if not isinstance(settings, dict):
            raise ScenarioError(f"settings: expected a table of key = value, got {settings!r}")
        for k, v in settings.items():
            if k in raw:
                raise ScenarioError(f"settings.{k}: given both in [settings] and at the top")
            if k not in DEFAULTS and k != "dt":
                raise ScenarioError(f"settings.{k}: unknown key (known: dt, "
                                    f"{', '.join(DEFAULTS)})")
            raw[k] = v
    controller = raw.get("controller", DEFAULTS["controller"])
    if controller not in CONTROLLERS:
        return raw  # refused by validate, naming the controller
    from armctl.simulation import group_fields

    subgroups = {p.split(".")[0] for p in group_fields("gains", controller) if "." in p}
    for name in sorted(subgroups & set(raw)):
        gains = raw.get("gains", {})
        if not isinstance(gains, dict) or name in gains:
            raise ScenarioError(f"{name}: given both as [{name}] and as [gains.{name}]")
        raw["gains"] = {**gains, name: raw.pop(name)}
    return raw


def _check_group(group: str, table: Any, controller: str) -> dict[str, Any]:
    """The checked overrides ``{path: value}`` of one group table; ScenarioError naming
    ``group.key``."""
    from armctl import overrides
    from armctl.simulation import group_fields

    if table is None:
        return {}
    if not isinstance(table, dict):
        raise ScenarioError(f"{group}: expected a table of key = value, got {table!r}")
    try:
        return overrides.check(group, table, group_fields(group, controller))
    except (TypeError, ValueError) as exc:
        raise ScenarioError(str(exc)) from None


def check_gains(controller: str, gains: Any, key: str = "gains") -> dict[str, Any]:
    """Checks a table of gain overrides for ``controller``: any field of its params
    (docs/PARAMETERS.md), nested tables or dotted names, each of its field's type; returns
    the checked ``{path: value}``. :class:`ScenarioError` names ``<key>.<path>``."""
    gains = {} if gains is None else gains
    if not isinstance(gains, dict):
        raise ScenarioError(f"{key}: expected a table of name = value, got {gains!r}")
    from armctl import overrides
    from armctl.simulation import group_fields

    try:
        return overrides.check(key, gains, group_fields("gains", controller))
    except (TypeError, ValueError) as exc:
        raise ScenarioError(str(exc).replace("unknown field", f"unknown gain for {controller}")
                            ) from None


def load(path: str | Path) -> dict[str, Any]:
    """Reads a TOML scenario file; returns its raw table (validate it with :func:`validate`)."""
    path = Path(path)
    data = read_toml_file(path, "scenario")
    unknown = [k for k in data if k not in KEYS]
    if unknown:
        raise ScenarioError(f"{path}: {unknown[0]}: unknown key (known: {', '.join(KEYS)})")
    robot = data.get("robot")
    if isinstance(robot, dict) and isinstance(robot.get("urdf"), str) and \
            not Path(robot["urdf"]).is_absolute():  # relative to the scenario file
        data["robot"] = {**robot, "urdf": str(path.parent / robot["urdf"])}
    return data


def to_simulate_kwargs(sc: dict[str, Any]) -> dict[str, Any]:
    """Maps a validated scenario onto the keyword arguments of :func:`armctl.simulate`."""
    if sc.get("robot"):
        rob = sc["robot"]
        kw = {"controller": sc["controller"], "implementation": sc["implementation"],
              "robot": rob["robot"], "plant": rob["plant"],
              "payload": rob["payload"], "armature": rob["armature"],
              **{k: rob[k] for k in ("damping", "frictionloss") if rob.get(k) is not None},
              "n_nodes": sc["nodes"], "gains": dict(sc["gains"]),
              "known_fraction": sc["known_fraction"],
              "disturbance": dict(sc["disturbance"]), "dt": sc["dt"],
              "substeps": sc["substeps"], "duration": sc["duration"],
              "hardened": sc["hardened"]}
        kw.update({k: sc[k] for k in ("q0", "qd0") if sc.get(k) is not None})
        return kw
    return {
        "controller": sc["controller"],
        "implementation": sc["implementation"],
        "n_nodes": sc["nodes"],
        "gains": dict(sc["gains"]),
        "known_fraction": sc["known_fraction"],
        "arm": dict(sc.get("arm", {})),
        "nominal": dict(sc.get("nominal", {})),
        "disturbance": {**sc.get("disturbance", {}), "omega0": list(sc["omega0"])},
        "reference": dict(sc.get("reference", {})),
        "dt": sc["dt"],
        "substeps": sc["substeps"],
        "duration": sc["duration"],
        "q0": tuple(sc["q0"]),
        "qd0": tuple(sc["qd0"]),
        "width": sc["width"],
        "hardened": sc["hardened"],
    }
