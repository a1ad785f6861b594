#!/usr/bin/env bash
# The whole test suite: Rust unit and integration tests (the core against the
# SPEC, the FMU imported by the `fmi` crate, the C header), the benchmarks'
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
echo "==> benchmarks build"
cargo bench --locked --no-run
echo "==> FMPy tests of target/fmu/crane.fmu"
CRANE_FMU="$PWD/target/fmu/crane.fmu" .venv/bin/python -m pytest tests/python -q
