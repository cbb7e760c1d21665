#!/usr/bin/env bash
# The one test command: sets up what the tests need on a fresh machine and
# runs every Rust and Python test. `.ci/run` calls exactly this.
#
#   scripts/test.sh            # everything
#   SKIP_PYTHON=1 scripts/test.sh   # Rust only
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
VENV=${VENV:-$ROOT/.venv}

# The two-host test makes network namespaces with iproute2's `ip`.
if ! command -v ip >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
  echo "== installing iproute2"
  (apt-get update -qq && apt-get install -y -qq iproute2) >/dev/null
fi

# Disk is what a CI machine runs out of first (PyTorch's CUDA wheels are
# about 4 GB installed), so say up front how much there is.
echo "== disk: $(df -h . | awk 'NR==2 {print $4 " free of " $2}')"

# One-shot builds gain nothing from incremental state, which is gigabytes.
export CARGO_INCREMENTAL=${CARGO_INCREMENTAL:-0}

echo "== Rust: cargo test (workspace default members)"
cargo test --workspace --no-fail-fast

echo "== Rust: an installed teleopd runs without the source tree"
scripts/test_install.sh

if [ "${SKIP_PYTHON:-0}" = 1 ]; then
  exit 0
fi

echo "== Python: venv at $VENV"
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
fi
# No wheel cache: it would keep a second copy of PyTorch's wheels on disk.
"$VENV/bin/python" -m pip install -q --no-cache-dir --upgrade pip >/dev/null
"$VENV/bin/python" -m pip install -q --no-cache-dir -r python/requirements-test.txt

echo "== Python: build and install the bindings (maturin, release)"
(cd python && VIRTUAL_ENV="$VENV" PATH="$VENV/bin:$PATH" maturin develop --release --quiet)

echo "== Python: fixtures still match Pinocchio"
"$VENV/bin/python" scripts/gen_kinematics_fixtures.py --check

echo "== Python: pytest"
"$VENV/bin/python" -m pytest python/tests tests -q

echo "== disk: $(df -h . | awk 'NR==2 {print $4 " free of " $2}') after the tests"
