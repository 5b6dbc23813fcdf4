#!/usr/bin/env bash
# sanitize.sh — build the armctl_core module and the C++ tests with AddressSanitizer and
# UndefinedBehaviorSanitizer in a separate build dir, run CTest and a focused pytest subset
# under ASan, and exit non-zero on any sanitizer report or test failure.
#
#   scripts/sanitize.sh                      # build dir build/sanitize, pytest tests/parity/test_hardening.py
#   BUILD_DIR=build/asan-me PYTEST_ARGS="tests/parity/test_hardening.py tests/core/test_bench.py" scripts/sanitize.sh
#   SANITIZE_SCENARIO=1 scripts/sanitize.sh  # also the ~1 min "scenario" doctests (120 s runs)
#
# Environment: BUILD_DIR (default build/sanitize, relative to the repo), JOBS (default 2),
# PYTEST_ARGS (default tests/parity/test_hardening.py), SANITIZE_SCENARIO (default 0).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-build/sanitize}"
case "$BUILD_DIR" in /*) ;; *) BUILD_DIR="$ROOT/$BUILD_DIR" ;; esac
JOBS="${JOBS:-2}"
PYTEST_ARGS="${PYTEST_ARGS:-tests/parity/test_hardening.py}"
SAN="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
LOG_DIR="$BUILD_DIR/sanitizer-logs"

echo "== configure ($BUILD_DIR)"
# -O1 -g1 (line tables for the reports) and only N = 7 bound: the instrumented build of the
# pybind11 module is the slowest compile of the project, and the checked pytest subset uses N = 7.
# Without the Pinocchio parts (the URDF loader, the PinocchioModel bindings and their tests):
# instrumented, those units alone would double this pass's time and put CI over its budget;
# the generic n-joint core is still checked here through cpp/tests/test_n_joint.cpp.
cmake -S "$ROOT" -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DARMCTL_PY_NODE_COUNTS="${ARMCTL_PY_NODE_COUNTS:-7}" \
  -DARMCTL_BUILD_PYTHON=ON -DARMCTL_BUILD_TESTS=ON -DARMCTL_BUILD_BENCH=OFF \
  -DARMCTL_WITH_PINOCCHIO=OFF -DARMCTL_REQUIRE_PINOCCHIO=OFF \
  -Dpybind11_DIR="$(python3 -m pybind11 --cmakedir)" \
  -DCMAKE_CXX_FLAGS="$SAN" -DCMAKE_EXE_LINKER_FLAGS="$SAN" \
  -DCMAKE_SHARED_LINKER_FLAGS="$SAN" -DCMAKE_MODULE_LINKER_FLAGS="$SAN" >/dev/null
echo "== build (ninja -j$JOBS)"
ninja -C "$BUILD_DIR" -j "$JOBS"

rm -rf "$LOG_DIR" && mkdir -p "$LOG_DIR"
# log_path: every report also lands in a file, so a report from a child process counts too.
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_stack_use_after_return=1:log_path=$LOG_DIR/asan"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$LOG_DIR/ubsan"

status=0
echo "== ctest (C++ tests under ASan+UBSan)"
CTEST_EXCLUDE=(-E scenario)
[ "${SANITIZE_SCENARIO:-0}" = "1" ] && CTEST_EXCLUDE=()
(cd "$BUILD_DIR" && ctest --output-on-failure "${CTEST_EXCLUDE[@]}") || status=1

echo "== pytest under ASan ($PYTEST_ARGS)"
LIBASAN="$(${CXX:-c++} -print-file-name=libasan.so)"
LIBUBSAN="$(${CXX:-c++} -print-file-name=libubsan.so)"
# Python itself is not instrumented: preload the runtimes; CPython's arenas look like leaks.
(cd "$ROOT" && \
  LD_PRELOAD="$LIBASAN $LIBUBSAN" \
  ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" \
  PYTHONPATH="$BUILD_DIR:$ROOT/python" PYTHONMALLOC=malloc \
  python3 -m pytest -q -p no:cacheprovider $PYTEST_ARGS) || status=1

if compgen -G "$LOG_DIR/*" >/dev/null; then
  echo "== sanitizer reports:"
  cat "$LOG_DIR"/*
  status=1
fi
if [ "$status" -ne 0 ]; then
  echo "sanitize.sh: FAILED"
else
  echo "sanitize.sh: clean (ASan + UBSan: ctest and pytest $PYTEST_ARGS)"
fi
exit "$status"
