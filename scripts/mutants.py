"""Mutation check: does the test suite catch each plausible bug of scripts/mutants.toml?

For every mutant of the list: copy of the tree in a scratch directory (never the worktree),
replace the mutant's exact snippet (it must occur exactly once, else the mutant is "stale"
and the script fails), run the tests that judge it, restore the file. Python mutants run
pytest with the scratch copy's ``python/`` first on PYTHONPATH (the compiled core stays the
installed one); C++ mutants rebuild just the C++ semantics test target in a scratch CMake
build and are judged by CTest alone. The kill table (mutant, killed?, by which test, does that
test compare the two implementations?) replaces the marked section of docs/TESTING.md.

Exit status 0 only when every mutant is killed, none is stale or errored, and at least 90 %
are killed by a test that does not compare the implementations.

    bash scripts/mutants                 # all of them, rewrite docs/TESTING.md
    bash scripts/mutants --only ID ...   # some of them, table printed only
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import tomllib

ROOT = Path(__file__).resolve().parents[1]
#: Tests that judge a mutant by comparing the core with the reference (not by the paper).
COMPARING = ("tests/parity/test_core_vs_reference.py",)
#: The CTest entries a C++ mutant is judged by (built in the scratch tree).
CTEST_TARGETS = ("test_semantics", "test_per_joint_gains")
BEGIN, END = "<!-- mutants:begin -->", "<!-- mutants:end -->"
IGNORE = shutil.ignore_patterns(".venv", "build", "_build*", "results", ".git", "__pycache__",
                                "*.egg-info", ".pytest_cache", ".ruff_cache", "armctl-*",
                                "sweep_out", "*.so")


def compares(test: str) -> bool:
    return any(test.startswith(c) for c in COMPARING)


def run(cmd, cwd, env=None, timeout=1800):
    p = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    return p.returncode, p.stdout + p.stderr


class Judge:
    def __init__(self, scratch: Path, python: str):
        self.scratch, self.python = scratch, python
        self.env = dict(os.environ, PYTHONPATH=str(scratch / "python"),
                        PYTHONDONTWRITEBYTECODE="1")
        self.env.pop("CI", None)
        self.build = scratch / "_build_mutants"
        self.cmake_ready = False

    def check_python_path(self) -> None:
        rc, out = run([self.python, "-c", "import armctl; print(armctl.__file__)"],
                      self.scratch, self.env)
        if rc != 0 or not out.strip().startswith(str(self.scratch)):
            raise SystemExit(f"mutants: armctl does not import from the scratch copy: {out}")

    def pytest(self, spec: str) -> tuple[str, str]:
        """('pass' | 'fail' | 'error', first failing test)."""
        rc, out = run([self.python, "-m", "pytest", "-x", "-q", "-rf", "-p", "no:cacheprovider",
                       spec], self.scratch, self.env)
        if rc == 0:
            return "pass", ""
        m = re.search(r"^FAILED (\S+)", out, re.M)
        if rc == 1 and m:
            return "fail", m.group(1)
        return "error", out[-2000:]

    def ctest(self, targets: tuple[str, ...] = CTEST_TARGETS) -> tuple[str, str]:
        if not self.cmake_ready:
            gen = ["-G", "Ninja"] if shutil.which("ninja") else []
            rc, out = run(["cmake", "-S", str(self.scratch), "-B", str(self.build), *gen,
                           "-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG",
                           "-DARMCTL_BUILD_PYTHON=OFF", "-DARMCTL_BUILD_TESTS=ON",
                           "-DARMCTL_BUILD_BENCH=OFF"], self.scratch)
            if rc != 0:
                return "error", out[-2000:]
            self.cmake_ready = True
        rc, out = run(["cmake", "--build", str(self.build), "--parallel", "2", "--target",
                       *targets], self.scratch)
        if rc != 0:
            return "error", "build failed: " + out[-1500:]
        regex = "^(" + "|".join(targets) + ")$"
        rc, out = run(["ctest", "--test-dir", str(self.build), "--output-on-failure", "-R",
                       regex], self.scratch)
        if rc == 0:
            return "pass", ""
        m = re.search(r"TEST CASE:\s+(.+)", out)
        return "fail", "ctest " + "/".join(targets) + (f": {m.group(1).strip()}" if m
                                                      else "")

    def judge(self, spec: str) -> tuple[str, str]:
        if spec == "ctest":
            return self.ctest()
        if spec.startswith("ctest:"):  # named CTest entries, e.g. "ctest:test_mcw_laws"
            return self.ctest(tuple(spec[len("ctest:"):].split(",")))
        return self.pytest(spec)


def table(rows, stats) -> str:
    out = ["| # | mutant | area | the bug | killed | by | compares implementations |",
           "|---|---|---|---|---|---|---|"]
    for i, r in enumerate(rows, 1):
        why = r["why"].replace("|", "\\|")
        out.append(f"| {i} | `{r['id']}` | {r['area']} | {why} (`{r['file']}`) | "
                   f"{r['verdict']} | {('`' + r['by'] + '`') if r['by'] else '–'} | "
                   f"{r['compares']} |")
    out += ["", stats]
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--list", default=str(ROOT / "scripts" / "mutants.toml"))
    ap.add_argument("--only", nargs="*", help="mutant ids to run (no doc rewrite)")
    ap.add_argument("--doc", default=str(ROOT / "docs" / "TESTING.md"))
    ap.add_argument("--no-doc", action="store_true", help="print the table only")
    ap.add_argument("--keep", action="store_true", help="keep the scratch directory")
    args = ap.parse_args(argv)
    mutants = tomllib.loads(Path(args.list).read_text())["mutant"]
    ids = [m["id"] for m in mutants]
    if len(set(ids)) != len(ids):
        raise SystemExit("mutants: duplicate ids in the list")
    if args.only:
        unknown = set(args.only) - set(ids)
        if unknown:
            raise SystemExit(f"mutants: unknown ids {sorted(unknown)}")
        mutants = [m for m in mutants if m["id"] in args.only]
    t_start = time.monotonic()
    scratch = Path(tempfile.mkdtemp(prefix="armctl-mutants-"))
    try:
        shutil.copytree(ROOT, scratch, ignore=IGNORE, dirs_exist_ok=True)
        judge = Judge(scratch, sys.executable)
        judge.check_python_path()
        # Baseline: a judge must pass on the unmutated copy before it may kill anything. Run
        # lazily, the first time a judge is needed (judges listed only as a fallback, such as
        # the core-vs-reference comparison, then cost nothing while earlier judges kill).
        baseline_ok: set[str] = set()

        def baseline(spec: str, path: Path, original_text: str, mutated_text: str) -> None:
            if spec in baseline_ok:
                return
            path.write_text(original_text)
            try:
                res, detail = judge.judge(spec)
            finally:
                path.write_text(mutated_text)
            if res != "pass":
                raise SystemExit(f"mutants: baseline {spec} does not pass unmutated:\n{detail}")
            baseline_ok.add(spec)
            print(f"[mutants] baseline {spec}: pass", flush=True)

        rows = []
        for m in mutants:
            path = scratch / m["file"]
            text = path.read_text()
            row = {k: m[k] for k in ("id", "area", "why", "file")}
            row.update(by="", compares="–")
            n = text.count(m["original"])
            if n != 1:
                row["verdict"] = f"**stale** (snippet found {n}×)"
                rows.append(row)
                print(f"[mutants] {m['id']}: STALE ({n} matches)", flush=True)
                continue
            t0 = time.monotonic()
            mutated = text.replace(m["original"], m["replacement"])
            path.write_text(mutated)
            try:
                row["verdict"] = "**SURVIVED**"
                for spec in m["tests"]:
                    baseline(spec, path, text, mutated)
                    res, detail = judge.judge(spec)
                    if res == "fail":
                        row["verdict"], row["by"] = "yes", detail
                        row["compares"] = "yes" if compares(detail) else "no"
                        break
                    if res == "error":
                        row["verdict"] = "**error**"
                        row["by"] = spec
                        print(detail, file=sys.stderr)
                        break
            finally:
                path.write_text(text)
            rows.append(row)
            print(f"[mutants] {m['id']}: {row['verdict']} by {row['by'] or '-'} "
                  f"({time.monotonic() - t0:.1f} s)", flush=True)
    finally:
        if not args.keep:
            shutil.rmtree(scratch, ignore_errors=True)
    killed = [r for r in rows if r["verdict"] == "yes"]
    independent = [r for r in killed if r["compares"] == "no"]
    elapsed = time.monotonic() - t_start
    ok = len(killed) == len(rows) and len(independent) >= 0.9 * len(rows)
    stats = (f"{len(rows)} mutants: {len(killed)} killed, {len(independent)} of them "
             f"({100 * len(independent) / max(len(rows), 1):.0f} %) by a test that does not "
             f"compare the two implementations; {len(rows) - len(killed)} not killed. "
             f"Run time {elapsed / 60:.1f} min (`bash scripts/mutants`).")
    md = table(rows, stats)
    print(md)
    if not args.only and not args.no_doc:
        doc = Path(args.doc)
        text = doc.read_text()
        if BEGIN not in text or END not in text:
            raise SystemExit(f"mutants: {doc} has no {BEGIN} ... {END} section")
        head, rest = text.split(BEGIN, 1)
        _, tail = rest.split(END, 1)
        doc.write_text(f"{head}{BEGIN}\n{md}\n{END}{tail}")
        print(f"[mutants] wrote the kill table to {doc}")
    print(f"[mutants] {'OK' if ok else 'FAILED'}: {stats}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
