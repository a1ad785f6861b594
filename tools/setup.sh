#!/usr/bin/env bash
# Installs what building and testing crane.fmu needs on a fresh Debian machine
# with a Rust toolchain, builds the release library and packages the unit:
#   - libclang-dev (the `fmi` crate's bindgen, used by the Rust import test)
#   - valgrind (the fuzz's shorter run under it, tools/test.sh)
#   - .venv with pinned FMPy, fmu-manipulation-toolbox and pytest
#   - target/fmu/crane.fmu
# Safe to run again: each step is skipped when already done.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! dpkg -s libclang-dev >/dev/null 2>&1 || ! command -v gcc >/dev/null 2>&1 || ! command -v valgrind >/dev/null 2>&1; then
  echo "==> installing libclang-dev, gcc and valgrind"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq libclang-dev gcc valgrind >/dev/null
fi

if [ ! -x .venv/bin/fmpy ] || ! .venv/bin/python -c "import fmpy, pytest, fmu_manipulation_toolbox" 2>/dev/null; then
  echo "==> creating .venv with FMPy"
  python3 -m venv .venv
  .venv/bin/pip install -q --disable-pip-version-check -r tools/requirements.txt
fi

echo "==> building the release library and packaging target/fmu/crane.fmu"
cargo build --release --locked
cargo run --release --locked --quiet --bin crane -- fmu --out target/fmu/crane.fmu
