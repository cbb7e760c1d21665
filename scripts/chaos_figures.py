#!/usr/bin/env python3
"""The fault figures of docs/faults.md: `teleopd run` (default configuration,
40 s) with a random stage SIGKILLed every 3 s, then every recording part
read with the standard Python reader (`mcap.reader.make_reader`).

    .venv/bin/python scripts/chaos_figures.py [--teleopd target/debug/teleopd] [--seconds 40] [--every 3] [--seed 1]

Prints Markdown: kills and restarts per stage, parts and how many the
standard reader reads, and per part the messages kept, the glove samples
kept against those the master sent while that part's recorder ran, what the
killed recorder's tail lost, and what was sent while no recorder ran.
Glove samples are numbered by the master (100 Hz, from 0 after a restart),
so the samples sent are known from the numbers on both sides of a gap.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from mcap.reader import make_reader

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from stage_processes import STAGES, stage_pids  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
GLOVE = "telehand/master/glove"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--teleopd", default=str(ROOT / "target" / "debug" / "teleopd"))
    ap.add_argument("--seconds", type=float, default=40.0)
    ap.add_argument("--every", type=float, default=3.0)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    tmp = Path(tempfile.mkdtemp(prefix="telehand-chaos-"))
    config = (ROOT / "config" / "teleopd.toml").read_text()
    config = config.replace("duration_s = 20.0", f"duration_s = {a.seconds}")
    config = config.replace('ipc_namespace = ""', 'ipc_namespace = "chaos_figures"')
    config = config.replace('out_dir = "out"', f'out_dir = "{tmp / "out"}"')
    (tmp / "teleopd.toml").write_text(config)
    proc = subprocess.Popen([a.teleopd, "--config", tmp / "teleopd.toml", "run"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    kills: list[tuple[int, str]] = []  # (CLOCK_MONOTONIC ns, stage)
    t0 = time.monotonic()
    try:
        while True:
            time.sleep(max(0.0, t0 + a.every * (len(kills) + 1) - time.monotonic()))
            if time.monotonic() - t0 > a.seconds - 1.0 or proc.poll() is not None:
                break
            stage = rng.choice(STAGES)
            pids = stage_pids(proc.pid)
            if stage in pids:
                os.kill(pids[stage], signal.SIGKILL)
                kills.append((time.monotonic_ns(), stage))
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    report = (tmp / "out" / "report.md").read_text()
    restarts = {}
    for stage in STAGES:
        row = next(line for line in report.splitlines() if line.startswith(f"| {stage} |"))
        restarts[stage] = int(row.strip().strip("|").split("|")[-1])
    parts = [Path(p) for p in re.findall(r"^Recording: (.+)$", report, re.M)]

    print(f"# teleopd run, {a.seconds:.0f} s, a random stage SIGKILLed every {a.every:.0f} s (seed {a.seed})\n")
    print(f"exit status {proc.returncode}\n")
    print("| stage | kills | restarts |\n|---|---|---|")
    for s in STAGES:
        print(f"| {s} | {sum(1 for _, k in kills if k == s)} | {restarts[s]} |")
    rows, readable, glove = [], 0, []
    for part in parts:
        try:
            with open(part, "rb") as f:
                n, g = 0, []
                for _, channel, message in make_reader(f).iter_messages():
                    n += 1
                    if channel.topic == GLOVE:
                        g.append((message.log_time, json.loads(message.data)["header"]["seq"]))
            readable += 1
            rows.append((part.name, n))
            glove.append(g)
        except Exception as e:  # noqa: BLE001 - the figure is whether it reads
            rows.append((part.name, f"unreadable: {type(e).__name__}"))
            glove.append([])
    print(f"\n{len(parts)} parts, {readable} read whole by `mcap.reader.make_reader(f).iter_messages()`\n")
    record_kills = [t for t, s in kills if s == "record"]
    print("| part | messages | glove samples kept / sent while it recorded | lost in the killed recorder's tail | glove samples sent while no recorder ran |")
    print("|---|---|---|---|---|")
    for i, ((name, n), g) in enumerate(zip(rows, glove)):
        if not g:
            print(f"| {name} | {n} | | | |")
            continue
        last_t, last_seq = g[-1]
        nxt = glove[i + 1][0] if i + 1 < len(glove) and glove[i + 1] else None
        killed_at = next((t for t in record_kills if t > last_t), None) if i + 1 < len(parts) else None
        # Samples the master sent after this part's last: to the next part's
        # first if the master was not restarted in between (its numbers go on).
        if nxt is not None and nxt[1] > last_seq:
            gap = nxt[1] - last_seq - 1
            # At 100 Hz: the ones sent before the kill were in the lost chunk.
            tail = min(gap, round((killed_at - last_t) * 1e-9 * 100)) if killed_at else 0
            unrecorded = gap - tail
        else:
            gap, tail, unrecorded = None, None, None
        # Within the part, the master's numbers run on except where it was
        # restarted: each run from its first to its last number was sent.
        runs, first = [], g[0][1]
        for (_, p), (_, q) in zip(g, g[1:]):
            if q < p:
                runs.append(p - first + 1)
                first = q
        runs.append(last_seq - first + 1)
        sent = sum(runs) + (tail or 0)
        sent_txt = f"{len(g)} / {sent}" + (f" ({len(runs)} master lives)" if len(runs) > 1 else "")
        if killed_at:
            lost = f"{tail} samples, {(killed_at - last_t) * 1e-9:.2f} s" if tail is not None else f"{(killed_at - last_t) * 1e-9:.2f} s"
        else:
            lost = "nothing (finished)" if i + 1 == len(parts) else "–"
        print(f"| {name} | {n} | {sent_txt} | {lost} | {'' if unrecorded is None else unrecorded} |")
    print()
    section = report[report.index("## Recording") :]
    print("The report's own account:\n")
    print(section)


if __name__ == "__main__":
    main()
