#!/usr/bin/env bash
# All tests: formatting and lints, the Rust unit and integration tests, and the FMU
# tests that drive the packaged FMU with fmpy and libcosim.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh

cargo fmt --all -- --check
cargo clippy --release --all-targets -- -D warnings
cargo build --release
cargo test --release
RUSTDOCFLAGS="-D warnings" cargo doc --release --no-deps --quiet
TOWERWSE_SKIP_BUILD=1 .venv/bin/python -m pytest fmu-tests -q
