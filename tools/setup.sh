#!/usr/bin/env bash
# Installs what building and testing crane.fmu needs on a fresh Debian machine
# with a Rust toolchain, builds the release library and packages the unit:
#   - libclang-dev (the `fmi` crate's bindgen, used by the Rust import test)
#   - libtbb12 (ecospy's library links it: the Ecos importer test)
#   - valgrind (the fuzz's shorter run under it, tools/test.sh)
#   - .venv with pinned FMPy, fmu-manipulation-toolbox, pytest and cargo-zigbuild (which
#     brings zig: the unit's library is linked against glibc 2.28), Dask, pyarrow, tqdm,
#     matplotlib, the co-simulation masters libcosimpy and ecospy (tests/python/test_importers.py),
#     and the sweep package python/crane_sweep (command crane-sweep), editable; made while
#     the command line builds
#   - the command line that packages, as CRANE_PACKAGER says: the whole one, target/release/crane
#     (cli, the default), or `crane fmu` alone, target/packager/crane (package: tools/demo.sh)
#   - the portable unit library target/x86_64-unknown-linux-gnu/release/libcrane.so
#     (`--lib --no-default-features`: no plots, studies or threads in the unit)
#   - target/fmu/crane.fmu (FMI 2.0) and beside it target/fmu/crane-fmi3.fmu (FMI 3.0, the
#     same library), carrying the binaries of the platforms in CRANE_PLATFORMS, a comma-separated
#     list of linux64, win64 (tools/build-windows.sh: MinGW-w64, wine, minutes) and aarch64-linux
#     (tools/build-aarch64.sh: the FMI 3.0 unit only, cross-built, tested under qemu-user), or
#     `all` for every one. The default is the host's platform alone (linux64 on x86_64), the
#     quickest first unit: no cross toolchain, no second standard library.
# Safe to run again: each step is skipped when already done.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! dpkg -s libclang-dev >/dev/null 2>&1 || ! dpkg -s libtbb12 >/dev/null 2>&1 || ! command -v gcc >/dev/null 2>&1 \
  || ! command -v readelf >/dev/null 2>&1 || ! command -v valgrind >/dev/null 2>&1; then
  echo "==> installing libclang-dev, libtbb12, gcc, binutils and valgrind"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq libclang-dev libtbb12 gcc binutils valgrind >/dev/null
fi

# the host's platform unless told otherwise; `all` is expanded here only to pick the builds
# (crane fmu reads `all` itself)
if [ -z "${CRANE_PLATFORMS:-}" ]; then
  case "$(uname -m)" in
    x86_64) CRANE_PLATFORMS=linux64 ;;
    # FMI 2.0 names no aarch64 folder: its unit carries the x86_64 library, cross-built
    aarch64) CRANE_PLATFORMS=linux64,aarch64-linux ;;
    *) echo "setup.sh: no binary for a $(uname -m) host; set CRANE_PLATFORMS (linux64, win64, aarch64-linux, all)" >&2
       exit 1 ;;
  esac
fi
builds=",$CRANE_PLATFORMS,"
[ "$CRANE_PLATFORMS" = all ] && builds=",linux64,win64,aarch64-linux,"
echo "==> platforms: $CRANE_PLATFORMS (CRANE_PLATFORMS=all: linux64, win64 and aarch64-linux)"

# The command line that packages the units (`crane fmu`), as CRANE_PACKAGER says:
#   cli (the default): the whole command line, release, target/release/crane, which
#     tests/python and tools/test.sh run too;
#   package (tools/demo.sh): `crane fmu` alone (feature `package`: no plots, PDF fonts,
#     studies or progress bars) in Cargo.toml's unoptimised profile `packager`,
#     target/packager/crane; a fraction of the whole command line's build, so the first unit
#     costs about one build of the library, the unit's.
# Either is the same src/package.rs; only what else is compiled with it differs.
case "${CRANE_PACKAGER:-cli}" in
  cli) packager=(--release) ;;
  package) packager=(--profile packager --no-default-features --features package) ;;
  *) echo "setup.sh: CRANE_PACKAGER=${CRANE_PACKAGER} is neither cli (the whole command line) nor package (crane fmu alone)" >&2
     exit 1 ;;
esac
# The venv (about a minute of pip, mostly on one core) is made while the command line builds
# (cargo does not need it; the unit's build below does: cargo-zigbuild and zig come with it).
make_venv() {
  if [ ! -x .venv/bin/fmpy ] || [ ! -x .venv/bin/cargo-zigbuild ] \
    || ! .venv/bin/python -c "import fmpy, pytest, fmu_manipulation_toolbox, ziglang, dask, distributed, pyarrow, tqdm, matplotlib, libcosimpy, ecospy" 2>/dev/null; then
    echo "==> creating .venv with FMPy and Dask"
    python3 -m venv .venv
    .venv/bin/pip install -q --disable-pip-version-check -r tools/requirements.txt
  fi
  if [ ! -x .venv/bin/crane-sweep ] || ! .venv/bin/python -c "import crane_sweep" 2>/dev/null \
    || [ "$(.venv/bin/python -c 'import crane_sweep, pathlib; print(pathlib.Path(crane_sweep.__file__).resolve().parents[2])')" \
         != "$(cd python/crane_sweep && pwd -P)" ]; then
    echo "==> installing python/crane_sweep (crane-sweep) into .venv"
    .venv/bin/pip install -q --disable-pip-version-check --no-deps -e python/crane_sweep
  fi
}
make_venv &
venv_job=$!
# whatever fails, the script ends only once pip has: no venv is left half made behind it
trap 'wait' EXIT
echo "==> building the command line (${CRANE_PACKAGER:-cli}) and the unit's portable library (glibc 2.28)"
# the command line only: the library's rlib (and its cdylib with the same features, which rustc
# emits in the same invocation) with it; the unit's library is the separate build below
cargo build --locked "${packager[@]}" --bin crane
wait "$venv_job" || { echo "setup.sh: making .venv (tools/requirements.txt) failed" >&2; exit 1; }
# cargo-zigbuild finds zig through the venv's python-zig (package ziglang); the unit is built
# as the benchmarks measure it (tools/unit-build.sh)
source tools/unit-build.sh
PATH="$PWD/.venv/bin:$PATH" unit_build cargo-zigbuild --target x86_64-unknown-linux-gnu.2.28

# ---- win64: binaries/win64/crane.dll (tools/build-windows.sh installs MinGW-w64, wine64 and,
# without rustup's Windows target, Debian's Rust; it is built after the Linux library, so
# `crane fmu` sees it as current) ----
case "$builds" in
  *,win64,*) bash tools/build-windows.sh ;;
esac
# ---- end win64 ----

# ---- aarch64-linux: binaries/aarch64-linux/crane.so of the FMI 3.0 unit (tools/build-aarch64.sh
# installs the aarch64 cross compiler, its C runtime and qemu-user and, without rustup's aarch64
# target, Debian's Rust) ----
case "$builds" in
  *,aarch64-linux,*) bash tools/build-aarch64.sh ;;
esac
# ---- end aarch64-linux ----

echo "==> packaging target/fmu/crane.fmu and target/fmu/crane-fmi3.fmu ($CRANE_PLATFORMS)"
cargo run --locked --quiet "${packager[@]}" --bin crane -- fmu --platforms "$CRANE_PLATFORMS" \
  --out target/fmu/crane.fmu --linux64-binary target/x86_64-unknown-linux-gnu/release/libcrane.so
