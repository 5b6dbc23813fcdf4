"""Driver of the CLI fuzz cases (tests/frontend/test_fuzz_frontend.py): runs many ``armctl`` command
lines in one process, each through ``armctl.cli.main(argv)`` with stderr captured, and prints
one JSON result per case: the exit status, stderr, and whether an exception escaped main().

Usage: ``python tests/frontend/fuzz_cli_driver.py CASES.json`` (a list of argv lists). Run
by the test in a subprocess under an address-space limit (RLIMIT_AS)."""

from __future__ import annotations

import contextlib
import io
import json
import sys
import traceback


def main(path: str) -> int:
    import armctl.cli as cli

    cases = json.loads(open(path).read())
    results = []
    for argv in cases:
        err, out = io.StringIO(), io.StringIO()
        escaped = None
        code = None
        try:
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
                code = cli.main(argv)
        except SystemExit as exc:  # main() must return, never exit
            escaped = f"SystemExit({exc.code!r})"
        except BaseException:  # noqa: BLE001 - recorded as a crash of main()
            escaped = traceback.format_exc()
        results.append({"argv": argv, "code": code, "stderr": err.getvalue(),
                        "escaped": escaped})
    json.dump(results, sys.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
