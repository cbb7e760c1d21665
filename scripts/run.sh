#!/usr/bin/env bash
# The main job on a fresh machine: build the daemon and run it on its
# embedded default configuration (synthetic operator, emulated 5G link,
# the Rust hand plant) for run.duration_s (20 s). Extra arguments go to
# teleopd, e.g. `scripts/run.sh --duration 0` runs until Ctrl-C.
# Output: out/report.md, out/teleopd.mcap, out/config.toml.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p teleopd
exec target/release/teleopd "$@" run
