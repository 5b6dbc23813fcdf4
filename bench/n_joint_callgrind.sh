#!/usr/bin/env bash
# Instruction counts per call of the n = 7 measurements of armctl_bench_pinocchio (callgrind):
# independent of the machine's load, unlike the medians. Each measurement runs alone
# (--quick --only NAME: 3,520 calls); per call = (its run's count − a run with no
# measurement) / 3,520.
#   bash bench/n_joint_callgrind.sh [path/to/armctl_bench_pinocchio]
set -euo pipefail
BIN=${1:-build/bench/armctl_bench_pinocchio}
CALLS=3520
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
count() {
  valgrind --tool=callgrind --callgrind-out-file="$TMP/cg.out" "$BIN" --quick --only "$1" \
    >/dev/null 2>"$TMP/err"
  grep -o 'refs: *[0-9,]*' "$TMP/err" | tr -dc '0-9'
}
BASE=$(count "no such measurement")
for name in \
    "pinocchio crba + computeCoriolisMatrix + computeGeneralizedGravity" \
    "pinocchio::rnea" \
    "armctl dynamics_terms (M, C, G)" \
    "armctl mcw_g (M a + C w + G, one pass)" \
    "armctl mcw_g + observer terms" \
    "armctl FV step (N = 7), one pass" \
    "armctl FV step (N = 7), matrix path" \
    "armctl backstepping step (N = 7), one pass" \
    "armctl backstepping step (N = 7), matrix path" \
    "armctl FV step (N = 7), hardened (observer on), one pass" \
    "armctl FV step (N = 7), hardened (observer on), matrix path" \
    "armctl backstepping step (N = 7), observer on, one pass" \
    "armctl backstepping step (N = 7), observer on, matrix path"; do
  N=$(count "$name")
  printf '%-64s %8d instructions/call\n' "$name" $(( (N - BASE) / CALLS ))
done
