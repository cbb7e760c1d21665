"""The MuJoCo hand as the daemon's plant process: `teleopd run` with
`slave.plant = "external"` and the stage `plant` (python -m
telehand.sim.plant, a real iceoryx2 peer through the `iceoryx2` package).
The recording must show the commands reaching MuJoCo (the plant applies
the slave's torques), the slave publishing MuJoCo's measured state (not a
Rust plant's), and the object following the operator's intent."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("iceoryx2")
from mcap.reader import make_reader  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]



def read(path: Path) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            out.setdefault(channel.topic, []).append(json.loads(message.data))
    return out


def test_mujoco_plant_process_closes_the_loop(tmp_path, teleopd):
    overlay = (ROOT / "config" / "teleopd-mujoco.toml").read_text()
    overlay = overlay.replace("[run]\n", f'[run]\nduration_s = 8.0\nipc_namespace = "pytest_plant"\n')
    overlay = overlay.replace('out_dir = "out/mujoco"', f'out_dir = "{tmp_path / "out"}"')
    overlay = overlay.replace('command = [".venv/bin/python", "-m", "telehand.sim.plant"]',
                              f'command = ["{sys.executable}", "-m", "telehand.sim.plant"]')
    cfg = tmp_path / "mujoco.toml"
    cfg.write_text(overlay)
    run = subprocess.run([teleopd, "--config", cfg, "run"], capture_output=True, timeout=120)
    report = (tmp_path / "out" / "report.md").read_text()
    assert run.returncode == 0, run.stderr.decode()[-3000:]
    plant_row = next(line for line in report.splitlines() if line.startswith("| plant"))
    assert plant_row.rstrip().endswith("| 0 |"), plant_row  # never restarted
    assert int(plant_row.split("|")[2]) > 4000, plant_row  # its own statistics: MuJoCo ticks

    m = read(tmp_path / "out" / "teleopd.mcap")
    plant, states, commands = m["telehand/plant/state"], m["telehand/slave/hand_state"], m["telehand/slave/hand_command"]
    # MuJoCo stepped in real time at 1 kHz for most of the run
    assert len(plant) > 4000, len(plant)
    # the slave's hand state is MuJoCo's measurement, bit for bit
    by_pose = {tuple(p["object"]["position"]) + tuple(p["q"][:4]): p for p in plant}
    forwarded = [s for s in states if tuple(s["object"]["position"]) + tuple(s["q"][:4]) in by_pose]
    assert len(forwarded) > 0.9 * len(states) > 300, (len(forwarded), len(states))
    # the plant applied the slave's torques (within the motors' limits)
    taus = {tuple(np.round(c["tau"], 12)) for c in commands if c["mode"] == 0}
    applied = sum(tuple(np.round(p["tau"], 12)) in taus for p in plant[len(plant) // 2 :])
    assert applied > 0.9 * (len(plant) - len(plant) // 2), applied
    # held (never more than 30 mm from the grasp) and following the intent
    ref = np.array(plant[0]["object"]["position"])
    assert max(np.linalg.norm(np.array(p["object"]["position"]) - ref) for p in plant) < 0.03
    master = [s for s in m["telehand/stats"] if s["stage"] == 0]
    assert master[-1]["tracking_rms_rad"] < 0.1, master[-1]
    theta = np.array([s["object_rotation"] for s in states])
    assert np.abs(theta).max() > 0.05  # it turned
