"""The tracked files are self-contained: no pointer to files outside the repository, to
reading notes, to issue numbers, or to one machine's absolute paths."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BINARY = (".png", ".pdf", ".npz", ".parquet", ".ico", ".jpg", ".gz")

# each pattern written so that this file does not match itself
FORBIDDEN = {
    "a path outside the repository": re.compile(r"\.\./" + "shared"),
    "the reading notes": re.compile(r"\bNOT" + r"ES\b"),
    "an issue number": re.compile(r"\b[Ii]ss" + r"ue\s*#?\d+"),
    "an issue or PR reference (#N)": re.compile(r"(?<![\w&/#])" + "#" + r"\d+\b(?![\w.-])"),
    "the core issue": re.compile(r"the core " + "issue"),
    "an absolute machine path": re.compile(r"(?<![\w.])/(?:wo" + r"rk|ro" + r"ot|ho" + r"me)/"),
}


def tracked_files() -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True,
                             check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return [ROOT / p for p in out.decode().split("\0") if p and not p.endswith(BINARY)]


def offending_lines(text: str) -> list[tuple[int, str, str]]:
    hits = []
    for n, line in enumerate(text.splitlines(), 1):
        for what, pattern in FORBIDDEN.items():
            if pattern.search(line):
                hits.append((n, what, line.strip()[:120]))
    return hits


def test_the_patterns_catch_what_they_must():
    bad = ["see ../" + "shared/paper", "(NOT" + "ES §2)", "Targets of iss" + "ue 4",
           "fixed in #" + "12", "the core " + "issue", "built in /wo" + "rk/main/build",
           "/ro" + "ot/.cache/x", "/ho" + "me/user/armctl"]
    for text in bad:
        assert offending_lines(text), text
    fine = ["#include <armctl/armctl.hpp>", "colour #1f77b4", "Fig. 12b", "x_{d,1}",
            "docs/DESIGN.md errata", "a work/ folder", "see `armctl.metrics.tracks`",
            "## 2. Sampling", "std::array<double, 2>"]
    for text in fine:
        assert not offending_lines(text), text


def test_no_tracked_file_points_outside_the_repository():
    hits = []
    for path in tracked_files():
        if path == Path(__file__).resolve() or not path.is_file():
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        hits += [f"{path.relative_to(ROOT)}:{n}: {what}: {line}"
                 for n, what, line in offending_lines(text)]
    assert not hits, "\n".join(hits)
