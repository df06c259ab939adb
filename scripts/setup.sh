#!/usr/bin/env bash
# Installs what building and testing towerwse needs on a fresh Debian/Ubuntu machine:
# libclang (bindgen, used by fmi-sys to read the official FMI headers) and a Python
# virtual environment with the pinned FMU test tools. Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! ldconfig -p 2>/dev/null | grep -qE 'libclang(-[0-9.]+)?\.so'; then
  echo "setup: installing libclang-dev (needed by bindgen in fmi-sys)"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq libclang-dev >/dev/null
fi

if ! command -v cargo >/dev/null 2>&1; then
  echo "setup: cargo is not on PATH; install Rust (rustup) first" >&2
  exit 1
fi

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv for the FMU tests"
  python3 -m venv .venv
fi
.venv/bin/python -m pip install -q --disable-pip-version-check -r fmu-tests/requirements.txt
# ROSCO's libdiscon.so for the DISCON-interface tests (the library only, no Python deps).
.venv/bin/python -m pip install -q --disable-pip-version-check --no-deps -r fmu-tests/requirements-rosco.txt
