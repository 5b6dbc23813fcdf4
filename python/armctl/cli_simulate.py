"""``armctl simulate``: one closed loop from options and/or a TOML scenario, written as
figures, data, ``summary.json`` and ``manifest.json`` (registered by :mod:`armctl.cli`)."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from armctl import metrics, output, plots, scenario
from armctl.output import CliError
from armctl.registry import CONTROLLERS, REGISTRY
from armctl.robots import ROBOTS
from armctl.simulation import default_gains, simulate


def _parse_gain(text: str) -> tuple[str, object]:
    if "=" not in text:
        raise CliError(f"--gain: expected NAME=VALUE, got {text!r}")
    name, value = (s.strip() for s in text.split("=", 1))
    if value.lower() in ("true", "false"):
        return name, value.lower() == "true"
    try:
        return name, float(value)
    except ValueError:
        return name, value


def scenario_from_args(args) -> dict:
    """The validated scenario: the TOML file (if any), then the options on top of it."""
    raw = scenario.load(args.scenario) if args.scenario else {}
    raw = dict(raw)
    _robot_options(raw, args)
    for key in ("controller", "implementation", "duration", "known_fraction", "omega0", "q0",
                "qd0", "nodes", "width", "substeps", "hardened"):
        value = getattr(args, key)
        if value is not None:
            raw[key] = value
    if args.dt is not None:
        raw.pop("rate", None)
        raw["dt"] = args.dt
    if args.rate is not None:
        raw.pop("dt", None)
        raw["rate"] = args.rate
    gains = raw.get("gains", {})
    gains = dict(gains) if isinstance(gains, dict) else gains  # a non-table fails validate()
    for text in args.gain or ():
        if not isinstance(gains, dict):
            break
        name, value = _parse_gain(text)
        gains[name] = value
    if args.adaptive_law is not None and isinstance(gains, dict):
        gains["adaptive_law"] = args.adaptive_law
    if gains:
        raw["gains"] = gains
    for text in args.set or ():
        _apply_set(raw, text)
    try:
        return scenario.validate(raw)
    except scenario.ScenarioError as exc:
        where = f"{args.scenario}: " if args.scenario else ""
        raise scenario.ScenarioError(f"{where}{exc}") from None


def _joint_values(text: str):
    """``--damping``/``--frictionloss``: one number or comma-separated numbers (one a joint)."""
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number or numbers separated by commas, "
                                         f"got {text!r}") from None
    return values[0] if len(values) == 1 else values


def _robot_options(raw: dict, args) -> None:
    """``--robot NAME|URDF``, ``--plant``, ``--payload``, ``--damping``, ``--frictionloss``
    into the raw scenario's ``[robot]`` table (on top of the file's)."""
    robot = getattr(args, "robot", None)
    table = raw.get("robot")
    if robot is not None:
        table = {k: v for k, v in (table if isinstance(table, dict) else {}).items()
                 if k not in ("name", "urdf", "locked_joints", "joints")}
        if robot in ROBOTS:
            table["name"] = robot
        elif robot.endswith(".urdf") or "/" in robot:
            table["urdf"] = robot
        else:
            raise CliError(f"--robot: unknown robot {robot!r}; known: {', '.join(ROBOTS)} "
                           "(or a path to a .urdf file)")
    for key in ("plant", "payload", "damping", "frictionloss"):
        value = getattr(args, key, None)
        if value is None:
            continue
        if not isinstance(table, dict):
            raise CliError(f"--{key}: applies to robot runs (give --robot or a [robot] table)")
        table = {**table, key: value}
    if table is not None:
        raw["robot"] = table


def _apply_set(raw: dict, text: str) -> None:
    """``--set group.field=value`` into the raw scenario: ``gains.safety.tau_max=50,20``,
    ``arm.m1=2.5``, ``nominal.m2=0.5``, ``disturbance.fd_frequency=2``, ``settings.duration=5``;
    a group of the controller's params may drop the ``gains.`` (``safety.tau_max=...``).
    The value is parsed for the field's type (docs/PARAMETERS.md); errors name the field."""
    from armctl import schema
    from armctl.simulation import group_fields

    path, eq, value = text.partition("=")
    path = path.strip()
    if not eq or not path:
        raise CliError(f"--set: expected GROUP.FIELD=VALUE, got {text!r}")
    group, _, rest = path.partition(".")
    controller = raw.get("controller", scenario.DEFAULTS["controller"])
    if controller not in CONTROLLERS:
        return  # refused by the scenario's check, naming the controller
    if group == "settings":
        key = rest
        if key not in (*scenario.DEFAULTS, "dt") or key in ("controller", "implementation"):
            raise CliError(f"--set {path}: unknown setting (known: dt, "
                                f"{', '.join(scenario.DEFAULTS)})")
        raw[key] = _setting(path, key, value)
        return
    if group not in scenario.GROUPS:
        group, rest = "gains", path
    fields = _robot_fields(raw, group, controller, path) if isinstance(raw.get("robot"), dict) \
        else group_fields(group, controller)
    if rest not in fields:
        raise CliError(f"--set {group}.{rest}: unknown field (known: "
                            f"{', '.join(group + '.' + p for p in fields) or 'none'})")
    table = raw.get(group, {})
    table = dict(table) if isinstance(table, dict) else {}
    table[rest] = schema.parse_text(fields[rest], value, name=f"{group}.{rest}")
    raw[group] = table


def _robot_fields(raw: dict, group: str, controller: str, path: str) -> dict:
    """The fields ``--set`` parses for a robot run: the n-joint params and disturbance."""
    from armctl import robot_sim

    if group not in ("gains", "disturbance"):
        raise CliError(f"--set {path}: the group {group!r} does not apply to robot runs "
                       "(gains and disturbance do)")
    table = raw["robot"]
    spec = table.get("name") or {k: table[k] for k in ("urdf", "locked_joints", "joints")
                                 if k in table}
    try:
        n = robot_sim.resolve_robot(spec).n
        if group == "gains":
            return robot_sim.gain_fields(controller, n, raw.get("nodes", 7))
        return robot_sim.group_fields("disturbance", n)
    except (TypeError, ValueError) as exc:
        raise scenario.ScenarioError(str(exc)) from None


def _setting(path: str, key: str, text: str):
    default = scenario.DEFAULTS.get(key, 1.0)
    t = text.strip()
    try:
        if isinstance(default, bool):
            if t.lower() not in ("true", "false"):
                raise ValueError
            return t.lower() == "true"
        if isinstance(default, int):
            return int(t)
        if isinstance(default, list):
            return [float(v) for v in t.split(",")]
        return float(t)
    except ValueError:
        raise CliError(f"--set {path}: expected a value like {default!r}, got "
                            f"{text!r}") from None


def cmd_simulate(args) -> int:
    from armctl import cli as _cli  # the CLI's helpers (imported late: it imports us)

    if str(args.out).strip() == "":
        raise CliError("--out: an empty path")
    sc = scenario_from_args(args)
    if (sc["implementation"] == "core" and REGISTRY[sc["controller"]].has_network
            and not sc.get("robot")):  # robot runs: robot_sim names the n-joint counts
        import armctl_core

        if sc["nodes"] not in armctl_core.NODE_COUNTS:
            raise scenario.ScenarioError(
                f"nodes: the compiled core is built for N in {armctl_core.NODE_COUNTS}, got "
                f"{sc['nodes']} (implementation = \"reference\" takes any N)")
    where = f"{args.scenario}: " if args.scenario and args.duration is None else ""
    try:
        scenario.check_memory(sc["duration"], sc["dt"], controller=sc["controller"])
    except scenario.ScenarioError as exc:
        raise scenario.ScenarioError(f"{where}{exc}") from None
    _cli._check_data_options(args)
    out = output.writable_dir(args.out)
    output.clear_previous(out)
    data_dir = output.writable_dir(out / "data") if args.data != "none" else None
    fig_dir = None if args.no_figures else output.writable_dir(out / "figures")
    on = f" on {sc['robot']['name']} ({sc['robot']['plant']})" if sc.get("robot") else ""
    output.progress(f"{sc['controller']}{on} at {plots.rate_label(sc['dt'])} "
              f"({sc['implementation']}), {sc['duration']:g} s simulated ...")
    t0 = time.perf_counter()
    result = simulate(**scenario.to_simulate_kwargs(sc))
    output.progress(f"      {result.status}; simulated in {time.perf_counter() - t0:.2f} s")
    formats = ("png", "pdf") if args.pdf else ("png",)
    name = output.run_name(result.controller, result.config["dt"], bool(sc.get("hardened")))
    files: dict = {"figures": []}
    if data_dir is not None:
        files.update(output.write_run_data(result, out, data_dir, name, args.data, args.csv_every))
    if fig_dir is not None:
        tag = plots.rate_tag(result.config["dt"])
        specs = plots.figure_specs(result)
        if sc.get("robot"):
            from armctl import robot_plots

            specs = robot_plots.figure_specs(result)
        files["figures"] = [output.rel(Path(path), out)
                            for stem, draw in specs
                            for path in plots.save(draw(result), fig_dir, f"{stem}_{tag}",
                                                   formats)]
    # steady window t >= 10 s as in the paper run; for runs of 20 s or less, the second half
    t_from = min(metrics.T_FROM, sc["duration"] / 2)
    summary = {"generated_by": "armctl simulate", "armctl_version": _cli._version(),
               "scenario": sc, "metrics": metrics.summarize(result, t_from=t_from),
               "tracks": metrics.tracks_report(result, t_from=t_from),
               "files": files}
    summary_path = out / "summary.json"
    summary_path.write_text(json.dumps(summary, indent=2, default=output._json_default) + "\n")
    written = ["summary.json", *files["figures"]] + ([files["data"]] if files.get("data")
                                                      else [])
    output.write_manifest(out, "armctl simulate", written)
    m = summary["metrics"]
    tr = summary["tracks"]
    print(f"status:   {result.status}; max|e| over t >= {m['t_from']:g} s = "
          f"{', '.join(f'{v:.3g}' for v in m['max_abs_e'])} rad; tracks: "
          f"{'yes' if tr['tracks'] else 'no'} (|e| <= {tr['e_tol']:g} rad, "
          f"|tau| <= {tr['tau_limit']:g} N·m)")
    if fig_dir is not None:
        print(f"figures:  {fig_dir}/ ({len(files['figures'])} files)")
    if files.get("data"):
        print(f"data:     {out / files['data']}")
    print(f"summary:  {summary_path}")
    return 0 if result.ok else 1


def _gain_help() -> str:
    parts = []
    for c, gains in default_gains().items():
        if gains:
            parts.append(f"{c}: " + ", ".join(f"{k}={v}" for k, v in gains.items()))
    return "; ".join(parts)



def _numbers(p, options) -> None:
    """One ``--key`` option per (scenario key, type, metavar), its help from the scenario."""
    for key, typ, metavar in options:
        p.add_argument("--" + key.replace("_", "-"), type=typ, metavar=metavar,
                       help=f"{scenario.DESCRIPTIONS[key]} "
                       f"(default: {scenario.DEFAULTS[key]:g})")


def add_simulate(sub) -> None:
    """Registers ``simulate`` on the subparsers of :func:`armctl.cli.build_parser`."""
    from armctl import cli as _cli  # the CLI's helpers (imported late: it imports us)

    d = scenario.DEFAULTS
    p = sub.add_parser(
        "simulate", help="run one closed loop and write its figures, data and metrics",
        description="Run one closed loop of the sec. 4 scenario (or a variation of it). "
        "Options override the values of --scenario FILE.toml, whose keys are the option names "
        "with '_' for '-' (and a [gains] table). The output folder gets figures/, data/, "
        "summary.json and manifest.json; a rerun into the same folder first deletes what the "
        "previous run listed in its manifest.")
    p.add_argument("--scenario", metavar="FILE.toml", help="TOML scenario file (same keys as "
                   "the options; options given here override it) (default: none, the sec. 4 "
                   "scenario)")
    p.add_argument("--controller", choices=CONTROLLERS,
                   help=f"{scenario.DESCRIPTIONS['controller']} (default: {d['controller']})")
    p.add_argument("--implementation", choices=("core", "reference"),
                   help=f"{scenario.DESCRIPTIONS['implementation']} "
                   f"(default: {d['implementation']})")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--rate", type=float, metavar="HZ",
                   help=f"{scenario.DESCRIPTIONS['rate']} (default: {d['rate']:g})")
    g.add_argument("--dt", type=float, metavar="S",
                   help=f"{scenario.DESCRIPTIONS['dt']} (default: 1/rate = {1 / d['rate']:g})")
    _numbers(p, (("duration", float, "S"), ("known_fraction", float, "F")))
    for key in ("omega0", "q0", "qd0"):
        p.add_argument(f"--{key}", type=float, nargs=2, metavar=("X1", "X2"),
                       help=f"{scenario.DESCRIPTIONS[key]} (default: {d[key][0]:g} "
                       f"{d[key][1]:g})")
    _numbers(p, (("nodes", int, "N"), ("width", float, "B"), ("substeps", int, "K")))
    p.add_argument("--robot", metavar="NAME|URDF",
                   help=f"run on a robot: a packaged one ({', '.join(ROBOTS)}) or a URDF "
                   "file; the controller knows known_fraction of its URDF, "
                   "torques limited to its effort limits (docs/ROBOTS.md) (default: the "
                   "paper's 2-link arm)")
    p.add_argument("--plant", choices=("armctl", "mujoco"),
                   help="robot runs: armctl's simulator on the Pinocchio model, or MuJoCo from "
                   "the same URDF (default: armctl)")
    p.add_argument("--payload", type=float, metavar="KG",
                   help="robot runs: a point mass at the last link, in the plant only "
                   "(default: 0)")
    for key, unit in (("damping", "N m s/rad"), ("frictionloss", "N m")):
        p.add_argument(f"--{key}", type=_joint_values, metavar="X|X1,...,Xn",
                       help=f"robot runs on --plant mujoco: joint {key} ({unit}) of MuJoCo's "
                       "plant, one value or one per joint, unknown to the controller "
                       "(default: 0)")
    p.add_argument("--gain", action="append", metavar="NAME=VALUE",
                   help="override one controller gain (repeatable) (default: the gains of "
                   "sec. 4.1, 4.2 and of the baselines: " + _gain_help() + ")")
    p.add_argument("--set", action="append", metavar="GROUP.FIELD=VALUE",
                   help="set any field of a group (repeatable): gains.<field> (any field of "
                   "the controller's params, e.g. gains.safety.tau_max=50,20 or "
                   "safety.tau_max=50,20), arm.<field> (the plant), nominal.<field> (the "
                   "controller's model), disturbance.<field>, reference.<field>, "
                   "settings.<key>; the fields: docs/PARAMETERS.md (default: none)")
    p.add_argument("--adaptive-law", choices=("consistent", "printed"),
                   help="FV adaptive laws: consistent with the paper's proof (the printed "
                   "(19) swaps the rates of a and theta) or as printed (default: consistent)")
    p.add_argument("--hardened", action="store_true", default=None,
                   help=f"{scenario.DESCRIPTIONS['hardened']} (default: off, the paper's FV)")
    p.add_argument("--out", default="armctl-simulate", metavar="DIR",
                   help="output folder, created if needed (default: armctl-simulate)")
    _cli._add_data_options(p)
    p.add_argument("--pdf", action="store_true",
                   help="also write every figure as PDF (default: PNG only)")
    p.add_argument("--no-figures", action="store_true",
                   help="write data and metrics only (default: figures too)")
    p.set_defaults(func=_cli.cmd_simulate)


