#!/usr/bin/env bash
# Tracking under the 5g link with and without prediction: `teleopd sim`
# (simulated clock, deterministic) for each predictor, 48 s of the default
# tasks. Writes docs/tracking.md.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p teleopd
tmp=$(mktemp -d)
{
  echo "# Tracking with and without prediction (5g link, simulated clock)"
  echo
  echo "Command: \`scripts/eval_tracking.sh\`. 48 s of the default configuration's"
  echo "tasks (steady operator; z, x, y rotations), Rust plant, \`5g\` link both ways,"
  echo "lookahead chosen from the measured round trip. Prediction error is"
  echo "|θ̂(t+m) − θ(t+m)| of the estimated intent; tracking error is the angle"
  echo "between the robot's object and the operator's estimated intent at the same instant."
  echo
  echo "| predictor | prediction error RMS (rad) | tracking error RMS (rad) | tracking p99 (rad) | lookahead (samples) |"
  echo "|---|---|---|---|---|"
  for p in hold constant-velocity kalman lstm attention-cnn; do
    m=models/attention_cnn.safetensors; [ "$p" = lstm ] && m=models/lstm.safetensors
    sed -e "s/^predictor = .*/predictor = \"$p\"/" -e "s|^model = .*|model = \"$m\"|" config/teleopd.toml > "$tmp/$p.toml"
    target/release/teleopd --config "$tmp/$p.toml" sim --duration 48 > "$tmp/$p.md"
    val() { grep -F "| $1 |" "$tmp/$p.md" | awk -F'|' '{gsub(/ rad| samples/,"",$3); gsub(/ /,"",$3); print $3}'; }
    echo "| $p | $(val 'prediction error RMS') | $(val 'tracking error RMS (object vs intent, same instant)') | $(val 'tracking error p99') | $(val 'lookahead at the end') |"
  done
} > docs/tracking.md
cat docs/tracking.md
