"""The MuJoCo hand as teleopd's plant process.

    python -m telehand.sim.plant --config out/config.toml

With `[slave] plant = "external"` the slave stops integrating its Rust
hand plant; this process holds the configured object (`[slave] shape`,
`size_m`, the slave's 50 g plastic object) in the slave's tripod grasp in
MuJoCo, applies the latest `HandCommand` torques it reads on
`telehand/slave/hand_command` (zero-order hold), steps the simulation in
real time at `[slave] plant_hz`, and publishes the measured joint state and
the simulated object pose (the paper's camera T) as a `HandState` on
`telehand/plant/state`, all over iceoryx2 through the `iceoryx2` package.
It sends heartbeats and statistics like every stage, so the supervisor
restarts it if it dies when started as the stage `plant` (add "plant" to
`run.stages`) and its row in the report shows its loop.

Start-up follows the stages' handshake: subscriber first, then the
publisher waits for the slave (and the recorder, if configured) before its
first sample. SIGINT/SIGTERM stop it cleanly.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
import tomllib
from typing import Any

import numpy as np

import telehand as th
from telehand import ipc

from .hand import TorqueHand, slave_object

__all__ = ["Plant", "main", "run", "slave_object"]


class Plant(TorqueHand):
    """The MuJoCo hand (`TorqueHand`) behind iceoryx2: commands in, states out."""

    def __init__(
        self,
        shape: str,
        size: float,
        inset: float = 0.0,
        start_q: dict[str, float] | None = None,
        grasp: str = "tripod",
    ) -> None:
        super().__init__(shape, size, inset, start_q, grasp)
        self.seq = 0

    def apply_command(self, command: ipc.HandCommand) -> bool:
        return self.apply(np.frombuffer(command.tau, dtype=np.float64))

    def state(self, now_ns: int, intent_seq: int) -> ipc.HandState:
        m = self.measurement()
        out = ipc.HandState()
        out.header.seq = self.seq
        out.header.stamp_ns = now_ns
        out.intent_seq = intent_seq
        for k in ("q", "qd", "tau", "object_rotation", "contact_normal_n"):
            getattr(out, k)[:] = m[k].tolist()
        out.object.position[:] = m["position"].tolist()
        out.object.orientation[:] = m["orientation"].tolist()
        self.seq += 1
        return out


def run(config: dict[str, Any], stop: list[bool], start_q: dict[str, float] | None = None) -> int:
    run_cfg, slave = config["run"], config["slave"]
    if slave.get("plant", "rust") != "external":
        print("telehand.sim.plant: slave.plant is not \"external\"; the slave would ignore this plant", file=sys.stderr)
        return 2
    ipc.check_layout()
    names = th.service_names()
    node = ipc.open_node(run_cfg.get("ipc_namespace", ""), "plant")
    cmd_svc = ipc.service(node, names["HAND_COMMAND"], ipc.HandCommand)
    commands = ipc.subscriber(cmd_svc, names["HAND_COMMAND"])
    state_svc = ipc.service(node, names["PLANT_STATE"], ipc.HandState)
    states = state_svc.publisher_builder().create()
    beat_svc = ipc.service(node, names["HEARTBEAT"], ipc.Heartbeat)
    beats = beat_svc.publisher_builder().create()
    stats_svc = ipc.service(node, names["STAGE_STATS"], ipc.StageStats)
    stats = stats_svc.publisher_builder().create()
    plant = Plant(slave["shape"], float(slave["size_m"]), float(slave.get("grasp_inset_m", 0.0)), start_q,
                  str(slave.get("grasp", "tripod")))
    # the slave, and the recorder when it runs, read the plant's state
    expected = 1 + ("record" in run_cfg["stages"])
    ipc.handshake(state_svc, states, expected, run_cfg["handshake_timeout_ms"] * 1e-3, names["PLANT_STATE"])
    dt = 1.0 / float(slave["plant_hz"])
    period = int(dt * 1e9)
    beat_every = 100_000_000
    next_tick = time.monotonic_ns()
    next_beat = next_tick
    intent_seq = 0
    rejected = 0
    ticks = misses = 0
    step_sum = step_max = 0.0
    while not stop[0]:
        now = time.monotonic_ns()
        if now < next_tick:
            if next_tick - now > 300_000:
                time.sleep((next_tick - now - 200_000) * 1e-9)
            continue
        # a late tick starts the schedule again instead of bursting to catch up
        if now - next_tick > period:
            misses += 1
        next_tick = next_tick + period if now - next_tick < 5 * period else now + period
        ticks += 1
        for c in ipc.drain(commands):
            if plant.apply_command(c):
                intent_seq = c.intent_seq
            else:
                rejected += 1
        dropped = plant.sim.dropped_at
        plant.step(dt)
        states.send_copy(plant.state(now, intent_seq))
        if dropped is None and plant.sim.dropped_at is not None:
            print(f"telehand.sim.plant: the object left the grasp at t = {plant.sim.t:.2f} s", file=sys.stderr)
        took = time.monotonic_ns() - now
        step_sum += took
        step_max = max(step_max, took)
        if now >= next_beat:
            next_beat = now + beat_every
            hb = ipc.Heartbeat()
            hb.header.seq = now // beat_every
            hb.header.stamp_ns = now
            hb.stage = ipc.STAGE_PLANT
            hb.pid = os.getpid()
            beats.send_copy(hb)
            st = ipc.StageStats()
            st.header = hb.header
            st.iterations, st.deadline_misses, st.rejected = ticks, misses, rejected
            st.mean_step_ns, st.max_step_ns = step_sum / ticks, step_max
            st.stage = ipc.STAGE_PLANT
            stats.send_copy(st)
    if rejected:
        print(f"telehand.sim.plant: {rejected} non-finite commands ignored", file=sys.stderr)
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", required=True, help="teleopd configuration (the supervisor passes out/config.toml)")
    ap.add_argument("--start-q", default="", metavar="JOINT=RAD,...",
                    help="start these URDF joints at these angles instead of the grasp pose (e.g. joint_1=0.0)")
    args = ap.parse_args(argv)
    try:
        start_q = {k.strip(): float(v) for k, v in (kv.split("=", 1) for kv in args.start_q.split(",") if kv.strip())}
    except ValueError:
        print(f"telehand.sim.plant: --start-q {args.start_q!r}: expected JOINT=RAD,...", file=sys.stderr)
        return 2
    try:
        with open(args.config, "rb") as f:
            config = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        print(f"telehand.sim.plant: {args.config}: {e}", file=sys.stderr)
        return 2
    stop = [False]

    def on_signal(_sig: int, _frame: Any) -> None:
        stop[0] = True

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    try:
        return run(config, stop, start_q)
    except Exception as e:  # a config key missing, a service that cannot be opened, ...
        print(f"telehand.sim.plant: {args.config}: {type(e).__name__}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
