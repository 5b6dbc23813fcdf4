"""Every ``--help`` of the command line: each option described once, with its real default,
no reStructuredText markup, no option without text."""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

try:
    import armctl.cli as cli
except ImportError:  # a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
    import armctl.cli as cli

COMMANDS = ("paper", "simulate", "sweep", "report")


def _subparsers():
    parser = cli.build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return parser, action.choices


def _help(cmd: str) -> str:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    env["COLUMNS"] = "100"
    p = subprocess.run([sys.executable, "-m", "armctl.cli", cmd, "--help"], capture_output=True,
                       text=True, env=env, timeout=120)
    assert p.returncode == 0 and not p.stderr, p.stderr
    return p.stdout


@pytest.mark.parametrize("cmd", COMMANDS)
def test_help_text_is_clean(cmd):
    text = _help(cmd)
    flat = " ".join(text.split())
    assert "(default: None)" not in flat and "[default:" not in flat
    assert "``" not in text and ":func:" not in text and ":data:" not in text
    assert "$" not in text and "\\" not in text  # no TeX either
    assert "NOT" + "ES" not in text and "iss" + "ue" not in text.lower()
    # no option shows two defaults
    for chunk in re.split(r"\n  (?=-)", text):
        assert chunk.count("(default:") <= 1, chunk


@pytest.mark.parametrize("cmd", COMMANDS)
def test_every_option_has_text_and_a_default_unless_it_is_required(cmd):
    _, subs = _subparsers()
    p = subs[cmd]
    for a in p._actions:
        if isinstance(a, argparse._HelpAction) or not a.option_strings:
            continue
        assert a.help and len(a.help) > 10, a.option_strings
        if a.dest == "runs":  # required in random mode, unused in grid mode: says so
            assert "required" in a.help
            continue
        assert "(default:" in a.help, a.option_strings


def test_defaults_shown_are_the_real_defaults():
    _, subs = _subparsers()
    for cmd in ("paper", "simulate"):
        for a in subs[cmd]._actions:
            if a.default not in (None, False, argparse.SUPPRESS) and a.option_strings \
                    and not isinstance(a, argparse._HelpAction):
                shown = re.search(r"\(default: ([^)]*)\)", a.help).group(1)
                value = a.default if not isinstance(a.default, float) else f"{a.default:g}"
                assert shown.startswith(str(value)), (a.option_strings, shown, a.default)
    from armctl import sweep

    study = sweep.Study()
    sub = subs["sweep"]
    for a in sub._actions:
        name = a.dest
        if hasattr(study, name) and name not in ("runs", "parameters", "gains", "t_from"):
            shown = re.search(r"\(default: ([^)]*)\)", a.help).group(1)
            v = getattr(study, name)
            v = ",".join(v) if isinstance(v, tuple) else (f"{v:g}" if isinstance(v, float)
                                                          else str(v))
            assert shown.startswith(v), (name, shown, v)
