"""The daemon's recording, read by a reader that is not ours: the Python
`mcap` package. A real multi-process run is stopped with SIGINT; the file
must be finalised (summary present), chunked, and every message must decode
as JSON that validates against its channel's JSON Schema (the `jsonschema`
package: field names, types, fixed array lengths; a NaN figure is written
as `null`, which the schema allows). Its Foxglove frames match Pinocchio
and the shipped layout reads from it (tests/recording_checks.py)."""

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import jsonschema
import pytest
from mcap.reader import make_reader
from recording_checks import check_frames, check_layout, read

ROOT = Path(__file__).resolve().parents[1]



def test_sigint_leaves_a_valid_mcap(tmp_path, teleopd):
    config = (ROOT / "config" / "teleopd.toml").read_text()
    config = config.replace('duration_s = 20.0', 'duration_s = 0.0')
    config = config.replace('ipc_namespace = ""', 'ipc_namespace = "pytest_mcap"')
    config = config.replace('out_dir = "out"', f'out_dir = "{tmp_path / "out"}"')
    cfg = tmp_path / "teleopd.toml"
    cfg.write_text(config)
    proc = subprocess.Popen([teleopd, "--config", cfg, "run"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        time.sleep(4.0)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err.decode()

    path = tmp_path / "out" / "teleopd.mcap"
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None, "finalised"
        assert len(summary.chunk_indexes) >= 1
        topics = {c.topic for c in summary.channels.values()}
        assert "telehand/master/glove" in topics and "telehand/slave/hand_state" in topics
        validators = {}
        for schema in summary.schemas.values():
            assert schema.encoding == "jsonschema"
            s = json.loads(schema.data)
            jsonschema.Draft202012Validator.check_schema(s)
            validators[schema.id] = jsonschema.Draft202012Validator(s)
        counts, nulls, stats = {}, 0, None
        for schema, channel, message in reader.iter_messages():
            body = json.loads(message.data)
            errors = list(validators[schema.id].iter_errors(body))
            assert not errors, (channel.topic, body, [e.message for e in errors])
            props = json.loads(schema.data)["properties"]
            assert set(body) == set(props), channel.topic
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.topic == "telehand/stats":
                stats = (schema.id, body)
                nulls += sum(v is None for v in body.values())
    print("StageStats figures written as null (NaN):", nulls)
    # The schema is not vacuous: a NaN figure (null) passes, a wrong type,
    # a missing field or an extra one does not.
    sid, body = stats
    v = validators[sid]
    assert v.is_valid({**body, "latency_p50_ms": None})
    assert not v.is_valid({**body, "latency_p50_ms": "NaN"})
    assert not v.is_valid({k: x for k, x in body.items() if k != "iterations"})
    assert not v.is_valid({**body, "extra": 1})
    assert not v.is_valid({**body, "header": {**body["header"], "seq": -1}})
    assert counts.get("telehand/master/glove", 0) > 200, counts
    assert counts.get("telehand/slave/intent", 0) > 200, counts
    assert counts.get("telehand/master/hand_state", 0) > 100, counts
    # What Foxglove gets (tests/recording_checks.py): every hand state's
    # link frames against Pinocchio, the URDF, the object; and every topic
    # and plot path of config/foxglove-layout.json reads from this recording.
    rec = read(path)
    assert check_frames(rec) > 100
    check_layout(rec, need_messages=True)


def test_the_recording_names_the_calibration_it_applied(tmp_path, teleopd):
    """`teleopd sim --record` writes which calibration the master applied
    (MCAP metadata `telehand.calibration`), and the matrix equals the file's;
    a missing calibration file is a start-up error naming it (exit 2)."""
    import tomllib

    out = tmp_path / "sim.mcap"
    done = subprocess.run([teleopd, "--duration", "1", "sim", "--record", out], capture_output=True, timeout=120)
    assert done.returncode == 0, done.stderr.decode()
    with open(out, "rb") as f:
        meta = {m.name: m.metadata for m in make_reader(f).iter_metadata()}
    cal = meta["telehand.calibration"]
    shipped = tomllib.loads((ROOT / "calibration" / "synthetic-steady.toml").read_text())
    assert cal["file"] == "calibration/synthetic-steady.toml" and cal["estimator"] == "glove"
    assert cal["operator"] == shipped["operator"] and cal["glove"] == shipped["glove"]
    matrix = json.loads(cal["matrix"])
    assert matrix == shipped["fit"]["matrix"]

    cfg = tmp_path / "bad.toml"
    cfg.write_text('[master]\ncalibration = "nowhere/ada.toml"\n')
    done = subprocess.run([teleopd, "--config", cfg, "sim"], capture_output=True, timeout=60)
    assert done.returncode == 2
    assert b"nowhere/ada.toml" in done.stderr and b"master.calibration" in done.stderr, done.stderr.decode()
