"""A glove SDK in another process: a Python UDP sender (docs/glove-udp.md,
written here from the format's table, not with telehand's encoder) drives
`teleopd run` with `master.glove_source = "udp"`.

Checked: the recording's glove samples are the sent encoders bit for bit;
fuzzed datagrams (random bytes, truncations, bad CRC, NaN encoders,
replays, a datagram delayed in transit) are counted by reason in the
master's statistics and the report, never crash the master and never reach
the estimator; a glove that goes silent stops the intents and the slave
holds."""

import json
import os
import random
import signal
import socket
import struct
import subprocess
import time
import zlib
from pathlib import Path

from mcap.reader import make_reader

ROOT = Path(__file__).resolve().parents[1]
GLOVE_REFERENCE = [0.0, 0.7, 0.0, 0.7, 0.0, 0.7, 0.0, 0.7, 0.6, 0.35, 0.3]
MS = 1_000_000


def datagram(seq: int, stamp_ns: int, enc: list[float]) -> bytes:
    body = b"THGL" + struct.pack("<BBHQQ11d", 1, 0, 11, seq, stamp_ns, *enc)
    return body + struct.pack("<I", zlib.crc32(body))


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def encoders(t: float) -> list[float]:
    import math
    e = list(GLOVE_REFERENCE)
    for k in (1, 3, 5, 7):  # the bends, as a hand turning an object
        e[k] += 0.2 * math.sin(2 * math.pi * 0.4 * t) + 1e-7 * random.random()
    return e


def test_udp_glove_drives_the_daemon_and_bad_datagrams_are_counted(tmp_path, teleopd):
    port = free_udp_port()
    config = (ROOT / "config" / "teleopd.toml").read_text()
    config = config.replace("duration_s = 20.0", "duration_s = 0.0")
    config = config.replace('ipc_namespace = ""', f'ipc_namespace = "pyudp{os.getpid() % 100000}"')
    config = config.replace('out_dir = "out"', f'out_dir = "{tmp_path / "out"}"')
    config = config.replace('glove_source = "synthetic"', 'glove_source = "udp"')
    config = config.replace('udp_bind = "127.0.0.1:27015"', f'udp_bind = "127.0.0.1:{port}"')
    config = config.replace("glove_max_age_ms = 50.0", "glove_max_age_ms = 300.0")
    cfg = tmp_path / "teleopd.toml"
    cfg.write_text(config)
    log = open(tmp_path / "teleopd.log", "w")
    proc = subprocess.Popen([teleopd, "--config", cfg, "run"], stdout=log, stderr=subprocess.STDOUT)
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    to = ("127.0.0.1", port)
    rng = random.Random(16)
    sent_valid: list[tuple[int, list[float]]] = []  # (seq, encoders) of every well-formed datagram
    malformed = out_of_order = 0
    seq = 0
    history: list[bytes] = []

    def send_valid(t: float) -> None:
        nonlocal seq
        enc = encoders(t)
        d = datagram(seq, time.monotonic_ns(), enc)
        tx.sendto(d, to)
        history.append(d)
        sent_valid.append((seq, enc))
        seq += 1

    def send_fuzz() -> None:
        nonlocal malformed, out_of_order
        kind = rng.choice(["random", "truncated", "crc", "nan", "replay"])
        good = datagram(seq + 1000, time.monotonic_ns(), encoders(0.0))
        if kind == "random":
            d = rng.randbytes(rng.choice([0, 1, 50, 116, 117, 400]))
        elif kind == "truncated":
            d = good[: rng.randrange(0, 116)]
        elif kind == "crc":
            b = bytearray(good)
            b[rng.randrange(0, 116)] ^= 1 << rng.randrange(8)
            d = bytes(b)
        elif kind == "nan":
            enc = encoders(0.0)
            enc[rng.randrange(11)] = rng.choice([float("nan"), float("inf"), -float("inf")])
            d = datagram(seq + 1000, time.monotonic_ns(), enc)
        else:
            d = rng.choice(history)  # an old datagram again: a duplicate or a replay
        tx.sendto(d, to)
        if kind == "replay":
            out_of_order += 1
        else:
            malformed += 1

    silence = None
    delayed_seq = None
    try:
        # Wait until the master listens, and a little for it to load its model.
        deadline = time.monotonic() + 60
        while "glove datagrams on udp" not in (tmp_path / "teleopd.log").read_text(errors="replace"):
            assert proc.poll() is None and time.monotonic() < deadline, (tmp_path / "teleopd.log").read_text()
            time.sleep(0.1)
        time.sleep(1.0)
        t0 = time.monotonic()
        next_t = t0
        while time.monotonic() - t0 < 6.0:
            t = time.monotonic() - t0
            if 2.0 <= t < 3.5:
                if silence is None:
                    silence = (time.monotonic_ns(), None)
                next_t += 0.01
                time.sleep(max(0.0, next_t - time.monotonic()))
                continue
            if silence is not None and silence[1] is None:
                silence = (silence[0], time.monotonic_ns())
            if delayed_seq is None and t > 4.5:
                # One datagram held up in the network for 600 ms (max age 300 ms): stale.
                enc = encoders(t)
                d = datagram(seq, time.monotonic_ns(), enc)
                time.sleep(0.6)
                tx.sendto(d, to)
                delayed_seq = seq
                sent_valid.append((seq, enc))
                seq += 1
                next_t = time.monotonic()
            send_valid(t)
            if rng.random() < 0.3:
                send_fuzz()
            next_t += 0.01
            time.sleep(max(0.0, next_t - time.monotonic()))
        time.sleep(0.5)  # the last statistics go out
        assert proc.poll() is None, "the master survived the fuzzing"
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()
    out = (tmp_path / "teleopd.log").read_text(errors="replace")
    assert proc.returncode == 130, out[-3000:]

    topics: dict[str, list[tuple[int, dict]]] = {}
    with open(tmp_path / "out" / "teleopd.mcap", "rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            topics.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
    glove = [m for _, m in topics["telehand/master/glove"]]
    master_stats = [m for _, m in topics["telehand/stats"] if m["stage"] == 0]
    last = master_stats[-1]

    # Counted by reason, exactly.
    assert last["input_malformed"] == malformed, (last, malformed)
    assert last["input_out_of_order"] == out_of_order, (last, out_of_order)
    assert last["input_stale"] >= 1, last
    # Nothing bad reached the estimator: it rejected no sample.
    assert last["rejected"] == 0, last

    # The recorded glove stream is the sent encoders, bit for bit, in order;
    # the only ones missing are those counted stale (the delayed one among them).
    by_seq = dict(sent_valid)
    recorded_seqs = [g["header"]["seq"] for g in glove]
    assert recorded_seqs == sorted(recorded_seqs) and len(set(recorded_seqs)) == len(recorded_seqs)
    for g in glove:
        s = g["header"]["seq"]
        assert s in by_seq, f"glove sample {s} was never sent"
        assert struct.pack("<11d", *g["encoders"]) == struct.pack("<11d", *by_seq[s]), s
    assert delayed_seq not in recorded_seqs
    assert len(glove) + last["input_stale"] == len(sent_valid), (len(glove), last["input_stale"], len(sent_valid))

    # A silent glove: no intent leaves the master, and the slave holds.
    quiet_from, quiet_to = silence
    intents = [t for t, _ in topics["telehand/master/intent"] if quiet_from + 50 * MS < t < quiet_to]
    assert intents == [], f"{len(intents)} intents while the glove was silent"
    held = [c for t, c in topics["telehand/slave/hand_command"] if quiet_from + 400 * MS < t < quiet_to]
    assert held and all(c["mode"] == 1 for c in held), "the slave holds once the intents stop"
    assert len(topics["telehand/master/intent"]) > 200

    # The report names the counts.
    report = (tmp_path / "out" / "report.md").read_text()
    assert f"{malformed} malformed / {last['input_stale']} stale / {out_of_order} out of order" in report, report
