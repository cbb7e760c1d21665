#!/usr/bin/env bash
# Glove sample to intent applied at the slave, across the real processes,
# with the `ideal` link (no emulated delay): what the process boundaries and
# loop rates cost. Then the same with the `5g` link for the paper's figures.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p teleopd
out=$(mktemp -d)
for link in ideal 5g; do
  sed -e "s/^to_robot = .*/to_robot = \"$link\"/" -e "s/^to_operator = .*/to_operator = \"$link\"/" \
      -e "s/^ipc_namespace = .*/ipc_namespace = \"bench_$link\"/" config/teleopd.toml > "$out/$link.toml"
  target/release/teleopd --config "$out/$link.toml" --duration 10 --out "$out/$link" run > /dev/null 2>&1
  echo "== link $link"
  grep -E '^\| (master|link|slave) \|' "$out/$link/report.md"
done
