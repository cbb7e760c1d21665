#!/usr/bin/env bash
# Rust kinematics (criterion) and Pinocchio (C++, the pin wheel) on the
# Allegro hand, back to back in one run, with the ratio per call.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo bench -p telehand-benches --bench kinematics -- --noplot 2>/dev/null \
  | awk '/^allegro\//{name=$1} /time:/{ for (i=1;i<=NF;i++) if ($i=="time:") k=i; v=$(k+3); u=$(k+4);
        if (u=="ns") ns=v; else if (u=="µs") ns=v*1000; else ns=v*1e6; sub("allegro/","",name); print name, ns }' \
  > target/bench_rust.txt
bash scripts/bench_pinocchio.sh > target/bench_pin.txt
echo "| call | telehand (Rust) ns | Pinocchio (C++) ns | Rust / Pinocchio |"
echo "|---|---|---|---|"
join <(sort target/bench_rust.txt) <(sort target/bench_pin.txt) | while read -r name rust pin; do
  printf "| %s | %.0f | %.0f | %.2f |\n" "$name" "$rust" "$pin" "$(echo "$rust / $pin" | bc -l)"
done
