#!/usr/bin/env bash
# An installed teleopd needs no source tree: `cargo install --path
# crates/teleopd` into a fresh root, then `teleopd sim` and `teleopd run`
# from an empty folder with this checkout hidden (a private mount namespace
# lays an empty tmpfs over it), so a model, URDF, calibration or layout
# read from the tree instead of the binary fails the run. Run by
# scripts/test.sh after `cargo test`.
#
#   scripts/test_install.sh
#
# It installs the debug profile from the shared target folder (`--debug`,
# CARGO_TARGET_DIR), which `cargo test` has just built: the same crates and
# files as a release install, in seconds instead of a release build of every
# dependency.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

echo "== install: cargo install --path crates/teleopd --root $TMP/root"
CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$ROOT/target} \
  cargo install --quiet --locked --debug --path crates/teleopd --root "$TMP/root"
BIN=$TMP/root/bin/teleopd
test -x "$BIN"

mkdir "$TMP/empty"
# Outside the empty folder: its own shared-memory namespace, so it never
# meets another daemon's services.
cat > "$TMP/install.toml" <<'TOML'
[run]
ipc_namespace = "t_install"
TOML

# The checks, run with the tree hidden where the machine allows it.
cat > "$TMP/check.sh" <<'SH'
set -euo pipefail
cd "$EMPTY"
if [ -n "${HIDE:-}" ]; then
  mount -t tmpfs -o size=1m,mode=0555 tmpfs "$HIDE"
  if [ -n "$(ls -A "$HIDE")" ]; then echo "the checkout is still visible"; exit 1; fi
fi
"$BIN" --config "$CONFIG" --duration 2 sim > sim.md
grep -q "simulated clock" sim.md
"$BIN" --config "$CONFIG" --duration 3 run > run.log 2>&1 || { cat run.log; exit 1; }
test -s out/report.md
test -s out/teleopd.mcap
test -s out/foxglove-layout.json
# The master loaded the attention-CNN and the calibration, the slave the URDF: from the binary.
grep -q "predictor attention-cnn" out/report.md
echo "sim and run from an empty folder: ok"
SH

export BIN EMPTY=$TMP/empty CONFIG=$TMP/install.toml
if unshare --mount --propagation private true 2>/dev/null; then
  echo "== install: teleopd sim and run from an empty folder, $ROOT hidden"
  HIDE=$ROOT unshare --mount --propagation private bash "$TMP/check.sh"
elif unshare --mount --map-root-user --propagation private true 2>/dev/null; then
  echo "== install: teleopd sim and run from an empty folder, $ROOT hidden (user namespace)"
  HIDE=$ROOT unshare --mount --map-root-user --propagation private bash "$TMP/check.sh"
else
  echo "== install: teleopd sim and run from an empty folder (no mount namespace here: the checkout is not hidden)"
  bash "$TMP/check.sh"
fi
