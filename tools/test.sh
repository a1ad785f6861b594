#!/usr/bin/env bash
# The whole test suite: Rust unit and integration tests (the core against the
# MODEL.md, the FMU imported by the `fmi` crate, the C header, the fuzz of the C
# functions), the same for the library as it ships (--lib --no-default-features),
# the documentation, a shorter run of the fuzz under valgrind, every benchmark
# once, and the FMPy tests of the packaged unit with every binary: x86_64 Linux natively,
# Windows under wine, aarch64 Linux under qemu-user (CRANE_PLATFORMS=all; the FMPy tests read
# it to know which binaries were built).
set -euo pipefail
cd "$(dirname "$0")/.."
export CRANE_PLATFORMS=all
bash tools/setup.sh
echo "==> cargo fmt --check"
cargo fmt --check
echo "==> cargo clippy"
cargo clippy --all-targets --locked -- -D warnings
echo "==> cargo clippy of the library as the unit ships it (--lib --no-default-features)"
cargo clippy --lib --tests --no-default-features --locked -- -D warnings
echo "==> cargo doc (every link resolves)"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --locked
echo "==> cargo test"
cargo test --release --locked
echo "==> the library's tests as the unit ships it (--lib --no-default-features)"
cargo test --release --locked --lib --no-default-features
echo "==> the fuzz at scale: 10^6 calls, FMI 2.0 and 3.0, each child under a 3 GiB address-space limit, 5 s a call"
FUZZ_CALLS=1000000 cargo test --release --locked --test fuzz fuzz_the_c_functions_with_seeded_random_calls -- --nocapture
echo "==> the fuzz's first calls under valgrind (no invalid access)"
fuzz_bin=$(cargo test --release --locked --test fuzz --no-run 2>&1 | grep -o 'target/release/deps/fuzz-[0-9a-f]*' | head -1)
# the episodes run in child processes of the test binary: --trace-children puts them under
# valgrind too (a valgrind error is the child's exit code 1, which fails the test); the
# address-space limit holds valgrind's own mappings as well, and fits
FUZZ_CALLS=20000 FUZZ_BUDGET_S=600 valgrind -q --trace-children=yes --error-exitcode=1 --leak-check=no \
  "$fuzz_bin" fuzz_the_c_functions_with_seeded_random_calls --test-threads=1
echo "==> every benchmark once (criterion's test mode)"
# with the release profile, so the tests' build is reused and no bench binary takes the bench
# profile's link-time optimization; the figures come from `cargo bench` (docs/speed.md)
cargo bench --locked --profile release -- --test
echo "==> FMPy tests of target/fmu/crane.fmu and target/fmu/crane-fmi3.fmu"
# -rs: a skipped test says why (none is skipped with every platform built)
CRANE_FMU="$PWD/target/fmu/crane.fmu" .venv/bin/python -m pytest tests/python -q -rs
