#!/usr/bin/env bash
# Builds the unit's 64-bit Windows binary, target/x86_64-pc-windows-gnu/release/crane.dll,
# from the same sources as the Linux one (so the same GUID and modelDescription.xml), and
# installs what building and testing it need on a fresh Debian machine:
#   - gcc-mingw-w64-x86-64: the MinGW-w64 linker (and the C compiler of the test importer)
#   - wine64: runs the test importer against the DLL (tests/python/test_windows.py)
#   - when rustup has no x86_64-pc-windows-gnu target (`rustup target add` needs rustup's
#     servers, which may be out of reach): Debian's rustc-web, rust-web-src and cargo-web,
#     whose rustc builds the standard library for the target from source (-Zbuild-std).
#
# Two routes, and the script says which one it took:
#   rustup  rustup's cargo with its installed target (tools/unit-build.sh, --target
#           x86_64-pc-windows-gnu);
#   debian  Debian's /usr/bin/cargo and /usr/bin/rustc (both 1.96, from cargo-web and
#           rustc-web) with RUSTC_BOOTSTRAP=1 -Zbuild-std=std,panic_unwind. Debian's cargo is
#           used, not rustup's: -Zbuild-std builds the library sources of the rustc it runs,
#           and a cargo of the same release is the one known to handle that source tree.
#
# The DLL is built like the Linux unit (--lib --no-default-features: no plots, fonts or
# studies) with panic = "unwind" (the release profile's), and libgcc linked statically, so
# that it imports only Windows system DLLs (a test checks the import list).
# Everything is cached in target/ (the standard library too): a second run takes seconds.
# Set CRANE_WINDOWS_ROUTE=debian or rustup to force a route.
set -euo pipefail
cd "$(dirname "$0")/.."

TARGET=x86_64-pc-windows-gnu
DLL="target/$TARGET/release/crane.dll"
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

apt_install gcc-mingw-w64-x86-64 wine64

route="${CRANE_WINDOWS_ROUTE:-}"
if [ -z "$route" ]; then
  if command -v rustup >/dev/null 2>&1 && rustup target list --installed 2>/dev/null | grep -qx "$TARGET"; then
    route=rustup
  else
    route=debian
  fi
fi

export CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER=x86_64-w64-mingw32-gcc
# libgcc (unwinding) linked into the DLL, so no libgcc_s_seh-1.dll has to ship with it
export CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS="-C link-arg=-static-libgcc"
# built as the benchmarks measure the unit (tools/unit-build.sh; the output is in release/)
source tools/unit-build.sh

start=$(date +%s)
case "$route" in
  rustup)
    echo "==> building $DLL: route rustup (rustup's installed $TARGET target, $(rustc --version))"
    unit_build cargo --target "$TARGET"
    ;;
  debian)
    apt_install rustc-web rust-web-src cargo-web
    # /usr/bin/cargo must be Debian's (cargo-web), not a rustup proxy placed there
    owner=$(dpkg -S /usr/bin/cargo 2>/dev/null | cut -d: -f1 || true)
    if [ "$owner" != "cargo-web" ]; then
      echo "build-windows.sh: /usr/bin/cargo does not come from Debian's cargo-web (owner: ${owner:-none})" >&2
      exit 1
    fi
    echo "==> building $DLL: route debian ($(/usr/bin/rustc --version), $(/usr/bin/cargo --version), -Zbuild-std)"
    RUSTC=/usr/bin/rustc RUSTDOC=/usr/bin/rustdoc RUSTC_BOOTSTRAP=1 \
      unit_build /usr/bin/cargo --target "$TARGET" -Zbuild-std=std,panic_unwind
    ;;
  *)
    echo "build-windows.sh: CRANE_WINDOWS_ROUTE must be rustup or debian, not $route" >&2
    exit 1
    ;;
esac
echo "==> $DLL: $(stat -c %s "$DLL") bytes, built in $(( $(date +%s) - start )) s (route $route)"
