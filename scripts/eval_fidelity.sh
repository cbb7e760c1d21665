#!/usr/bin/env bash
# The operator's view: the fidelity grid (every operator profile × O1-O12 ×
# x/y/z × ideal/5g/satellite × hold/constant-velocity/attention-cnn, and the
# paper's uncalibrated estimator on 5g) on the simulated clock, scored
# against the synthetic operator's truth. Writes docs/fidelity.md,
# docs/fidelity.csv, docs/fidelity-traces.csv and, with the project's venv,
# the plots docs/fidelity-*.png. About 15 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p teleopd
target/release/teleopd eval --output docs/fidelity.md "$@" > /dev/null
PY=${PYTHON:-.venv/bin/python}
if [ -x "$PY" ]; then
  "$PY" python/telehand/fidelity_plots.py docs/fidelity.csv docs/fidelity-traces.csv docs
fi
