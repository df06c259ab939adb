#!/usr/bin/env bash
# All tests: formatting and lints, the Rust unit and integration tests, and the FMU
# tests that drive the packaged FMUs (FMI 2.0 and FMI 3.0, one library) with fmpy and
# libcosim.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh

cargo fmt --all -- --check
cargo clippy --release --all-targets -- -D warnings
cargo clippy --release --lib --no-default-features -- -D warnings
# The FMU's runtime library (no `offline` feature, stripped), exporting the fmi2* and
# fmi3* functions: target/fmu/libtowerwse.so
cargo build --profile fmu --lib --no-default-features
# The plant FMU's library (the simulator as an FMU, feature `plant`): target/fmu-plant/
cargo build --profile fmu-plant --lib --no-default-features --features plant
cargo build --release
cargo test --release
RUSTDOCFLAGS="-D warnings" cargo doc --release --no-deps --quiet
TOWERWSE_SKIP_BUILD=1 .venv/bin/python -m pytest fmu-tests -q
