#!/usr/bin/env bash
# The main job: set up, build, and run `towerwse demo` on the built-in default turbine.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo build --profile fmu --lib --no-default-features
cargo build --release
./target/release/towerwse demo "$@"
