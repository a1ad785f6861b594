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
echo "==> the fuzz at scale: 10^6 calls, FMI 2.0 and 3.0, each child under a 3 GiB address-space limit, 5 s a call"
FUZZ_CALLS=1000000 cargo test --release --locked --test fuzz fuzz_the_c_functions_with_seeded_random_calls -- --nocapture
echo "==> the fuzz's first calls under valgrind (no invalid access)"
fuzz_bin=$(cargo test --release --locked --test fuzz --no-run 2>&1 | grep -o 'target/release/deps/fuzz-[0-9a-f]*' | head -1)
# the episodes run in child processes of the test binary: --trace-children puts them under
# valgrind too (a valgrind error is the child's exit code 1, which fails the test); the
# address-space limit holds valgrind's own mappings as well, and fits
FUZZ_CALLS=20000 FUZZ_BUDGET_S=600 valgrind -q --trace-children=yes --error-exitcode=1 --leak-check=no \
  "$fuzz_bin" fuzz_the_c_functions_with_seeded_random_calls --test-threads=1
echo "==> benchmarks build"
# that they build: with the release profile, so the tests' build is reused and no bench binary
# takes the bench profile's link-time optimization
cargo bench --locked --profile release --no-run
echo "==> FMPy tests of target/fmu/crane.fmu and target/fmu/crane-fmi3.fmu"
CRANE_FMU="$PWD/target/fmu/crane.fmu" .venv/bin/python -m pytest tests/python -q
