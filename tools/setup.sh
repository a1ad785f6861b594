#!/usr/bin/env bash
# Installs what building and testing crane.fmu needs on a fresh Debian machine
# with a Rust toolchain, builds the release library and packages the unit:
#   - libclang-dev (the `fmi` crate's bindgen, used by the Rust import test)
#   - .venv with pinned FMPy, fmu-manipulation-toolbox and pytest
#   - target/fmu/crane.fmu, carrying the binaries of the platforms in CRANE_PLATFORMS
#     (default linux64,win64; CRANE_PLATFORMS=linux64 builds no Windows part and needs
#     neither MinGW nor wine)
# Safe to run again: each step is skipped when already done.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! dpkg -s libclang-dev >/dev/null 2>&1 || ! command -v gcc >/dev/null 2>&1; then
  echo "==> installing libclang-dev and gcc"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq libclang-dev gcc >/dev/null
fi

if [ ! -x .venv/bin/fmpy ] || ! .venv/bin/python -c "import fmpy, pytest, fmu_manipulation_toolbox" 2>/dev/null; then
  echo "==> creating .venv with FMPy"
  python3 -m venv .venv
  .venv/bin/pip install -q --disable-pip-version-check -r tools/requirements.txt
fi

echo "==> building the release library and packaging target/fmu/crane.fmu"
cargo build --release --locked

# ---- win64: binaries/win64/crane.dll (tools/build-windows.sh installs MinGW-w64, wine64 and,
# without rustup's Windows target, Debian's Rust; it is built after the Linux library, so
# `crane fmu` sees it as current) ----
CRANE_PLATFORMS="${CRANE_PLATFORMS:-linux64,win64}"
case ",$CRANE_PLATFORMS," in
  *,win64,*) bash tools/build-windows.sh ;;
esac
# ---- end win64 ----

cargo run --release --locked --quiet --bin crane -- fmu --platforms "$CRANE_PLATFORMS" --out target/fmu/crane.fmu
