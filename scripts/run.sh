#!/usr/bin/env bash
# The main job on a fresh machine: build the daemon and run it on its
# embedded default configuration (synthetic operator, emulated 5G link,
# the Rust hand plant) for run.duration_s (20 s). Extra arguments go to
# teleopd, e.g. `scripts/run.sh --duration 0` runs until Ctrl-C.
# `--video FILE` (first) also renders the recording as FILE (.gif or .mp4)
# with `python -m telehand.view` from .venv (scripts/test.sh sets it up).
# Output: out/report.md, out/teleopd.mcap, out/config.toml; it ends by
# saying where they are and how to open them.
set -euo pipefail
cd "$(dirname "$0")/.."
video=""
if [[ "${1:-}" == "--video" ]]; then
    [[ $# -ge 2 ]] || { echo "scripts/run.sh: --video needs a file name (run.gif or run.mp4)" >&2; exit 2; }
    video="$2"
    shift 2
fi
cargo build --release -p teleopd
if [[ -z "$video" ]]; then
    exec target/release/teleopd "$@" run
fi
log=$(mktemp)
trap 'rm -f "$log"' EXIT
# Ctrl-C stops teleopd (exit 130, recording finished); the video is still made.
trap 'true' INT
status=0
target/release/teleopd "$@" run | tee -i "$log" || status=${PIPESTATUS[0]}
recording=$(sed -n 's/^  recording  //p' "$log" | head -n 1)
if [[ -z "$recording" ]]; then
    echo "scripts/run.sh: teleopd named no recording; no video" >&2
    exit "$status"
fi
if [[ ! -x .venv/bin/python ]]; then
    echo "scripts/run.sh: no .venv for the video (scripts/test.sh sets it up); then:" >&2
    echo "  .venv/bin/python -m telehand.view $recording --out $video" >&2
    exit "$status"
fi
.venv/bin/python -m telehand.view "$recording" --out "$video"
echo "  video      $video (any browser or video player opens it)"
exit "$status"
