#!/usr/bin/env bash
# Installs what armctl needs on a Debian 12 machine (run as root, or with sudo available) and
# builds it into a virtual environment, by default ./.venv (override with ARMCTL_VENV).
# Safe to rerun: it installs only what is missing, and rebuilds the C++ module incrementally.
set -euo pipefail
cd "$(dirname "$0")/.."

SUDO=""
if [ "$(id -u)" != 0 ] && command -v sudo >/dev/null 2>&1; then SUDO=sudo; fi

need=()
for pkg in libeigen3-dev doctest-dev g++ git; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg")
done
python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || need+=(python3-venv python3-dev)
if [ ${#need[@]} -gt 0 ]; then
  echo "[setup] apt-get install ${need[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}" >/dev/null
fi

VENV=${ARMCTL_VENV:-.venv}
if [ ! -x "$VENV/bin/python" ]; then
  echo "[setup] creating virtual environment $VENV"
  python3 -m venv "$VENV"
fi
PY="$VENV/bin/python"
"$PY" -m pip install -q --upgrade pip
# Build requirements installed up front so the build directory (build/) keeps stable paths and
# later builds are incremental.
# pin + cmeel-urdfdom-headers: Pinocchio's headers, libraries and CMake config (cmeel prefix),
# which the build finds for armctl::pinocchio and armctl_core.PinocchioModel.
"$PY" -m pip install -q "scikit-build-core>=0.10" "pybind11>=2.12" "pybind11-stubgen>=2.5" "numpy>=1.23" "mujoco>=3.1" ninja cmake \
  "pin>=3" cmeel-urdfdom-headers
echo "[setup] building and installing armctl (C++ core + Python package)"
"$PY" -m pip install -q --no-build-isolation ".[test,bench,study]"
"$PY" -c 'import armctl_core, armctl; print("[setup] armctl", armctl.__version__, "ready in", __import__("sys").prefix)'
