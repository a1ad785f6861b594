#!/usr/bin/env bash
# The whole test suite: Rust unit and integration tests (the core against the
# MODEL.md, the FMU imported by the `fmi` crate, the C header, the fuzz of the C
# functions), a shorter run of the fuzz under valgrind, the benchmarks'
# build, and the FMPy tests of the packaged unit.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
echo "==> cargo fmt --check"
cargo fmt --check
echo "==> cargo clippy"
cargo clippy --all-targets --locked -- -D warnings
echo "==> cargo test"
cargo test --release --locked
echo "==> the fuzz's first calls under valgrind (no invalid access)"
fuzz_bin=$(cargo test --release --locked --test fuzz --no-run 2>&1 | grep -o 'target/release/deps/fuzz-[0-9a-f]*' | head -1)
FUZZ_CALLS=20000 FUZZ_BUDGET_S=600 valgrind -q --error-exitcode=1 --leak-check=no "$fuzz_bin" --test-threads=1
echo "==> benchmarks build"
# that they build: with the release profile, so the tests' build is reused and no bench binary
# takes the bench profile's link-time optimization
cargo bench --locked --profile release --no-run
echo "==> FMPy tests of target/fmu/crane.fmu and target/fmu/crane-fmi3.fmu"
CRANE_FMU="$PWD/target/fmu/crane.fmu" .venv/bin/python -m pytest tests/python -q
