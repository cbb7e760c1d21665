#!/usr/bin/env bash
# Operator and robot on two "hosts": two network namespaces joined by a veth
# pair, `teleopd run` in each (master + link on the operator's, slave + link
# on the robot's), intents and hand states over DDS (ros2-client) between
# them. Everything stays on this machine: the namespaces have no route out.
#
#   scripts/two_hosts.sh [seconds] [link profile]     # default: 6 s, 5g
#   TELEOPD=target/release/teleopd scripts/two_hosts.sh 10 ideal
#   NETEM="delay 20ms 2.5ms" scripts/two_hosts.sh 10 ideal   # real delay on the veth (needs sch_netem)
#
# Needs root and iproute2 (`ip`). If namespaces are refused it says so and
# runs the same two daemons over loopback. The namespaces and the veth are
# removed on exit, whatever happens. Prints both reports and a summary line
# `two_hosts: mode=... intent_hop_p50_ms=... rtt_p50_ms=... applied=...`;
# exits non-zero unless intent reached the slave and hand state came back.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
SECONDS_RUN=${1:-6}
PROFILE=${2:-5g}
TELEOPD=${TELEOPD:-$ROOT/target/debug/teleopd}
[ -x "$TELEOPD" ] || { echo "two_hosts: build first (cargo build -p teleopd) or set TELEOPD" >&2; exit 2; }

TAG=$$
OPNS=th_op_$TAG
RBNS=th_rb_$TAG
VOP=thop$TAG
VRB=thrb$TAG
# A private /24 per run, from the pid: 10.<a>.<b>.0/24.
A=$(( 100 + TAG % 100 )); B=$(( (TAG / 100) % 250 ))
OPIP=10.$A.$B.1
RBIP=10.$A.$B.2
WORK=$(mktemp -d /tmp/telehand_two_hosts.XXXXXX)
PIDS=()

cleanup() {
  for p in "${PIDS[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]}"; do wait "$p" 2>/dev/null || true; done
  ip netns del "$OPNS" 2>/dev/null || true
  ip netns del "$RBNS" 2>/dev/null || true
  ip link del "$VOP" 2>/dev/null || true
  [ "${KEEP_WORK:-0}" = 1 ] || rm -rf "$WORK"
}
trap cleanup EXIT

echo "two_hosts: namespaces $OPNS $RBNS"
MODE=netns
if ! command -v ip >/dev/null 2>&1; then
  echo "two_hosts: iproute2 'ip' not found (apt-get install -y iproute2): running over loopback" >&2
  MODE=loopback
elif ! ip netns add "$OPNS" 2>"$WORK/netns.err"; then
  echo "two_hosts: the machine refused network namespaces ($(cat "$WORK/netns.err")): running over loopback" >&2
  MODE=loopback
else
  ip netns add "$RBNS"
  ip link add "$VOP" type veth peer name "$VRB"
  ip link set "$VOP" netns "$OPNS"
  ip link set "$VRB" netns "$RBNS"
  ip -n "$OPNS" addr add "$OPIP/24" dev "$VOP"
  ip -n "$RBNS" addr add "$RBIP/24" dev "$VRB"
  for ns in "$OPNS" "$RBNS"; do ip -n "$ns" link set lo up; done
  ip -n "$OPNS" link set "$VOP" up
  ip -n "$RBNS" link set "$VRB" up
  # DDS discovery uses multicast (239.255.0.1): route it onto the veth.
  ip -n "$OPNS" route add 224.0.0.0/4 dev "$VOP"
  ip -n "$RBNS" route add 224.0.0.0/4 dev "$VRB"
  if [ -n "${NETEM:-}" ]; then
    if ip netns exec "$OPNS" tc qdisc add dev "$VOP" root netem $NETEM 2>"$WORK/netem.err" &&
       ip netns exec "$RBNS" tc qdisc add dev "$VRB" root netem $NETEM; then
      echo "two_hosts: tc netem '$NETEM' on both ends of the veth"
    else
      echo "two_hosts: tc netem refused ($(cat "$WORK/netem.err")); no real delay added" >&2
      NETEM=""
    fi
  fi
fi
if [ "$MODE" = loopback ]; then OPIP=127.0.0.1; RBIP=127.0.0.1; fi

DOMAIN=$(( 1 + TAG % 200 ))
config() { # site stages address ipc_namespace
  sed -e "s/^duration_s = .*/duration_s = $SECONDS_RUN/" \
      -e "s/^stages = .*/stages = $2/" \
      -e "s|^out_dir = .*|out_dir = \"$WORK/$1\"|" \
      -e "s/^ipc_namespace = .*/ipc_namespace = \"$4\"/" \
      -e "s/^to_robot = .*/to_robot = \"$PROFILE\"/" \
      -e "s/^to_operator = .*/to_operator = \"$PROFILE\"/" \
      -e "s/^transport = \"iceoryx2\"/transport = \"dds\"/" \
      -e "s/^site = .*/site = \"$1\"/" \
      -e "s/^domain_id = .*/domain_id = $DOMAIN/" \
      -e "s/^networks = .*/networks = [\"$3\"]/" \
      config/teleopd.toml > "$WORK/$1.toml"
}
config operator '["master", "link"]' "$OPIP" "thop$TAG"
config robot '["slave", "link"]' "$RBIP" "thrb$TAG"

run_in() { # namespace site
  if [ "$MODE" = netns ]; then
    ip netns exec "$1" "$TELEOPD" --config "$WORK/$2.toml" run >"$WORK/$2.out" 2>"$WORK/$2.err" &
  else
    "$TELEOPD" --config "$WORK/$2.toml" run >"$WORK/$2.out" 2>"$WORK/$2.err" &
  fi
  PIDS+=($!)
}
run_in "$RBNS" robot
run_in "$OPNS" operator
STATUS=0
for p in "${PIDS[@]}"; do wait "$p" || STATUS=$?; done
PIDS=()

for site in operator robot; do
  echo "== $site host ($MODE${NETEM:+, netem $NETEM}, link profile $PROFILE)"
  cat "$WORK/$site/report.md" 2>/dev/null || { echo "(no report)"; tail -20 "$WORK/$site.err"; }
done

# | stage | iterations | misses | rejected | mean | max | p50 / p99 ms | ...
# The report writes "p50 / p99 ms", or "p50 / p99 µs" when both are under 1 ms.
field() { # file stage -> "p50 p99" of the latency column, in ms
  awk -F'|' -v s=" $2 " '$2 == s { f = $8; k = (f ~ /µs/) ? 0.001 : 1; gsub(/ ms| µs/, "", f); split(f, a, "/"); printf "%.3f %.3f", a[1] * k, a[2] * k }' "$1"
}
read -r HOP50 HOP99 <<<"$(field "$WORK/robot/report.md" link 2>/dev/null || echo "0 0")"
read -r RTT50 RTT99 <<<"$(field "$WORK/operator/report.md" master 2>/dev/null || echo "0 0")"
read -r LAT50 LAT99 <<<"$(field "$WORK/robot/report.md" slave 2>/dev/null || echo "0 0")"
echo "two_hosts: mode=$MODE netem=${NETEM:-none} profile=$PROFILE intent_hop_p50_ms=${HOP50:-0} intent_hop_p99_ms=${HOP99:-0} glove_to_slave_p50_ms=${LAT50:-0} glove_to_slave_p99_ms=${LAT99:-0} rtt_p50_ms=${RTT50:-0} rtt_p99_ms=${RTT99:-0}"
ok=$(awk -v a="${HOP50:-0}" -v b="${RTT50:-0}" 'BEGIN { print (a > 0 && b > 0) ? 1 : 0 }')
if [ "$ok" != 1 ] || [ "$STATUS" != 0 ]; then
  echo "two_hosts: FAILED (daemon status $STATUS; intent hop p50 ${HOP50:-0} ms, round trip p50 ${RTT50:-0} ms)" >&2
  for site in operator robot; do echo "-- $site stderr"; tail -15 "$WORK/$site.err" >&2; done
  exit 1
fi
