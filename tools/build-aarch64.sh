#!/usr/bin/env bash
# Builds the unit's aarch64 Linux binary, target/aarch64-unknown-linux-gnu/release/libcrane.so
# (binaries/aarch64-linux/crane.so of the FMI 3.0 unit), from the same sources as the x86_64
# one (so the same instantiation token and modelDescription3.xml), and installs what building
# and testing it need on a fresh Debian machine:
#   - gcc-aarch64-linux-gnu and libc6-dev-arm64-cross: the C compiler of the test importer
#     (tests/c/importer.c) and aarch64-linux-gnu-readelf, with the aarch64 C runtime it runs on
#   - qemu-user: runs the importer, an aarch64 program, on this x86_64 machine
#     (qemu-aarch64 -L /usr/aarch64-linux-gnu; tests/python/test_aarch64.py)
#   - when rustup has no aarch64-unknown-linux-gnu target and cannot add it (`rustup target
#     add` needs rustup's servers, which may be out of reach): Debian's rustc-web, rust-web-src
#     and cargo-web, whose rustc builds the standard library for the target from source
#     (-Zbuild-std), as tools/build-windows.sh does.
#
# The library is linked by cargo-zigbuild against glibc 2.28's symbols (zig carries their
# stubs, no sysroot needed), as the x86_64 unit is (tools/setup.sh): it loads on any aarch64
# Linux with glibc 2.28 or newer and needs only libc, libm, libgcc_s and the loader.
#
# Two routes, and the script says which one it took:
#   rustup  rustup's cargo with its installed target (tools/unit-build.sh through cargo-zigbuild,
#           --target aarch64-unknown-linux-gnu.2.28);
#   debian  Debian's /usr/bin/cargo and /usr/bin/rustc with RUSTC_BOOTSTRAP=1
#           -Zbuild-std=std,panic_unwind (tools/build-windows.sh says why Debian's cargo).
# Everything is cached in target/ (the standard library too): a second run takes seconds.
# Set CRANE_AARCH64_ROUTE=debian or rustup to force a route.
set -euo pipefail
cd "$(dirname "$0")/.."

TARGET=aarch64-unknown-linux-gnu
SO="target/$TARGET/release/libcrane.so"
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
APT_UPDATED=""

# apt-installs the named packages that are not installed yet.
apt_install() {
  local missing=()
  for p in "$@"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "==> installing ${missing[*]}"
  if [ -z "$APT_UPDATED" ]; then $SUDO apt-get update -qq; APT_UPDATED=1; fi
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
}

apt_install gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user

route="${CRANE_AARCH64_ROUTE:-}"
if [ -z "$route" ]; then
  route=debian
  if command -v rustup >/dev/null 2>&1; then
    if rustup target list --installed 2>/dev/null | grep -qx "$TARGET" \
      || timeout 300 rustup target add "$TARGET" >/dev/null 2>&1; then
      route=rustup
    fi
  fi
fi

# cargo-zigbuild (and the zig it runs) come with the venv tools/setup.sh makes
[ -x .venv/bin/cargo-zigbuild ] || { echo "build-aarch64.sh: no .venv/bin/cargo-zigbuild: run bash tools/setup.sh" >&2; exit 1; }
export PATH="$PWD/.venv/bin:$PATH"
# built as the benchmarks measure the unit (tools/unit-build.sh; the output is in release/)
source tools/unit-build.sh

start=$(date +%s)
case "$route" in
  rustup)
    echo "==> building $SO: route rustup (rustup's installed $TARGET target, $(rustc --version))"
    unit_build cargo-zigbuild --target "$TARGET.2.28"
    ;;
  debian)
    apt_install rustc-web rust-web-src cargo-web
    owner=$(dpkg -S /usr/bin/cargo 2>/dev/null | cut -d: -f1 || true)
    if [ "$owner" != "cargo-web" ]; then
      echo "build-aarch64.sh: /usr/bin/cargo does not come from Debian's cargo-web (owner: ${owner:-none})" >&2
      exit 1
    fi
    echo "==> building $SO: route debian ($(/usr/bin/rustc --version), $(/usr/bin/cargo --version), -Zbuild-std)"
    # cargo-zigbuild runs the cargo named by CARGO (and the first on PATH without it): Debian's
    CARGO=/usr/bin/cargo PATH="/usr/bin:$PATH" RUSTC=/usr/bin/rustc RUSTDOC=/usr/bin/rustdoc RUSTC_BOOTSTRAP=1 \
      unit_build "$PWD/.venv/bin/cargo-zigbuild" --target "$TARGET.2.28" -Zbuild-std=std,panic_unwind
    ;;
  *)
    echo "build-aarch64.sh: CRANE_AARCH64_ROUTE must be rustup or debian, not $route" >&2
    exit 1
    ;;
esac
echo "==> $SO: $(stat -c %s "$SO") bytes, built in $(( $(date +%s) - start )) s (route $route)"
