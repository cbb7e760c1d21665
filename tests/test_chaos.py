"""Chaos: SIGKILLs of random stages during a run, every stage at least
once, the recorder several times. Checked with readers that are not ours
(the Python `mcap` reader, `jsonschema`) and the URDF's limits:

- the run ends by its duration (exit 0) and its report counts every restart;
- every recording part, repaired or not, opens in the standard reader and
  every message validates against its channel's JSON Schema;
- in each part, each stream a stage numbers itself is contiguous except
  where that stage was restarted (it numbers from 0 again);
- every recorded hand command is finite and within the URDF's limits.

Bounded: a 24 s run, under a minute in all."""

import json
import math
import os
import random
import re
import signal
import subprocess
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import jsonschema
from mcap.reader import make_reader
from stage_processes import STAGES, stage_pids

ROOT = Path(__file__).resolve().parents[1]
# Streams numbered by the stage that writes them (the link forwards the
# master's and the slave's numbers, with the emulated link's losses).
OWN_STREAMS = {
    "telehand/master/glove": "master",
    "telehand/master/intent": "master",
    "telehand/slave/hand_state": "slave",
}


def hand_limits() -> tuple[list[float], list[float], list[float]]:
    """(lower, upper, effort) of joint_0..joint_15, telehand's joint order."""
    root = ET.parse(ROOT / "urdf" / "allegro_hand_right.urdf").getroot()
    by_name = {j.get("name"): j.find("limit") for j in root.iter("joint") if j.get("type") == "revolute"}
    lim = [by_name[f"joint_{i}"] for i in range(16)]
    return [float(x.get("lower")) for x in lim], [float(x.get("upper")) for x in lim], [float(x.get("effort")) for x in lim]


def test_random_sigkills_lose_nothing_but_the_chunk_in_flight(tmp_path, teleopd):
    config = (ROOT / "config" / "teleopd.toml").read_text()
    config = config.replace("duration_s = 20.0", "duration_s = 24.0")
    config = config.replace('ipc_namespace = ""', 'ipc_namespace = "pytest_chaos"')
    config = config.replace('out_dir = "out"', f'out_dir = "{tmp_path / "out"}"')
    cfg = tmp_path / "teleopd.toml"
    cfg.write_text(config)
    rng = random.Random(19)
    # Every stage at least once, the recorder three times, in random order.
    plan = STAGES + ["record", "record", rng.choice(["master", "link", "slave"])]
    rng.shuffle(plan)
    kills = {s: 0 for s in STAGES}
    proc = subprocess.Popen([teleopd, "--config", cfg, "run"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        time.sleep(2.5)
        for stage in plan:
            time.sleep(rng.uniform(1.0, 2.5))
            deadline = time.monotonic() + 10
            while stage not in (pids := stage_pids(proc.pid)):
                assert time.monotonic() < deadline, f"{stage} not running"
                time.sleep(0.05)
            os.kill(pids[stage], signal.SIGKILL)
            kills[stage] += 1
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    err = err.decode()
    assert proc.returncode == 0, err

    report = (tmp_path / "out" / "report.md").read_text()
    restarts = {}
    for stage in STAGES:
        row = next(line for line in report.splitlines() if line.startswith(f"| {stage} |"))
        restarts[stage] = int(row.strip().strip("|").split("|")[-1])
        # A loaded machine may also restart a stage for a late heartbeat.
        assert restarts[stage] >= kills[stage], (stage, kills, report)
    parts = [Path(p) for p in re.findall(r"^Recording: (.+)$", report, re.M)]
    assert len(parts) == restarts["record"] + 1, report
    assert f"{len(parts)} part(s), {len(parts)} readable" in report, report

    lower, upper, effort = hand_limits()
    for part in parts:
        with open(part, "rb") as f:
            reader = make_reader(f)
            assert reader.get_summary() is not None, f"{part} finished"
            validators, last_seq, breaks, commands, n = {}, {}, {}, 0, 0
            for schema, channel, message in reader.iter_messages():
                n += 1
                if schema.id not in validators:
                    s = json.loads(schema.data)
                    jsonschema.Draft202012Validator.check_schema(s)
                    validators[schema.id] = jsonschema.Draft202012Validator(s)
                body = json.loads(message.data)
                validators[schema.id].validate(body)
                topic = channel.topic
                if topic in OWN_STREAMS:
                    seq = body["header"]["seq"]
                    prev = last_seq.get(topic)
                    if prev is not None and seq != prev + 1:
                        # only where the stage numbering it restarted
                        assert seq < prev, f"{part}: {topic} jumps from {prev} to {seq}"
                        breaks[topic] = breaks.get(topic, 0) + 1
                    last_seq[topic] = seq
                if topic == "telehand/slave/hand_command":
                    commands += 1
                    for i in range(16):
                        tau, q = body["tau"][i], body["q_des"][i]
                        assert tau is not None and math.isfinite(tau) and abs(tau) <= effort[i] + 1e-9, (part, i, tau)
                        assert q is not None and lower[i] - 1e-9 <= q <= upper[i] + 1e-9, (part, i, q)
                        assert body["qd_des"][i] is not None and math.isfinite(body["qd_des"][i])
            for topic, b in breaks.items():
                assert b <= restarts[OWN_STREAMS[topic]], (part, topic, b, restarts)
            assert n > 0, f"{part} holds messages"
            print(f"{part.name}: {n} messages, {commands} hand commands, breaks {breaks}")
    print("kills", kills, "restarts", restarts)
