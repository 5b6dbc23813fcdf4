"""The compiled core and Pinocchio are required test dependencies (docs/TESTING.md): no test
module may skip on either, so a missing one fails the run instead of passing it quietly."""

from __future__ import annotations

import re
from pathlib import Path

TESTS = Path(__file__).resolve().parent
SKIP = re.compile(r"importorskip\(\s*[\"'](armctl_core|pinocchio|pin)[\"']"
                  r"|skipif\([^)]*\b(core|pin|pinocchio|armctl_core)\s+is\s+None")


def test_no_test_module_skips_on_the_core_or_pinocchio():
    hits = [f"{p.relative_to(TESTS)}:{i}: {line.strip()}"
            for p in sorted(TESTS.rglob("*.py")) if p.name != Path(__file__).name
            for i, line in enumerate(p.read_text().splitlines(), 1) if SKIP.search(line)]
    assert not hits, "\n".join(hits)


def test_the_scan_sees_every_folder():
    # the test modules live in folders by what they test (core/, reference/, parity/, ...)
    scanned = {p.relative_to(TESTS).parts[0] for p in TESTS.rglob("test_*.py")}
    assert {"core", "reference", "parity", "frontend", "cli", "studies"} <= scanned


def test_the_pattern_catches_a_skip():
    assert SKIP.search('core = pytest.importorskip("armctl_core")')
    assert SKIP.search("needs = pytest.mark.skipif(pin is None, reason='x')")
    assert not SKIP.search('pd = pytest.importorskip("pandas")')
