# Sourced by tools/setup.sh (Linux, through cargo-zigbuild) and tools/build-windows.sh: the one
# cargo invocation that builds the unit's library.
#
# The library is built as the benchmarks measure it, with the bench profile's settings
# (Cargo.toml: fat LTO, one code unit) put on the release profile for this build alone, and as
# the cdylib only (`cargo rustc --crate-type cdylib`). Cargo runs no LTO on a crate it also
# builds as an rlib (Cargo.toml's crate-type lists both), so `cargo build --lib` would ship
# the library without it: 1 071 instead of 916 instructions a linear communication step, the
# linear maneuver 17 % slower (docs/speed.md, "The build").

# unit_build CARGO [ARGS...]: CARGO (cargo, cargo-zigbuild or another cargo) builds the
# library with the ARGS added (the target, -Z flags); the output is in target/<target>/release/.
unit_build() {
  local cargo=$1
  shift
  CARGO_PROFILE_RELEASE_LTO=fat CARGO_PROFILE_RELEASE_CODEGEN_UNITS=1 \
    "$cargo" rustc --release --locked --lib --crate-type cdylib --no-default-features "$@"
}
