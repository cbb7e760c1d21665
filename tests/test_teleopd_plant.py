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

    # Haptic feedback from MuJoCo's contacts (docs/haptics.md): the tripod's
    # fingertips (index, middle, thumb) press and are felt; the ring finger
    # touches nothing, so the glove's ring and little fingers feel nothing.
    normal = np.array([p["contact_normal_n"] for p in plant[len(plant) // 2:]])
    assert (normal[:, [0, 1, 3]] > 0.5).mean() > 0.9, normal.mean(axis=0)
    assert not normal[:, 2].any(), "the ring fingertip touches nothing"
    feedback = np.array([s["feedback"] for s in states[len(states) // 2:]])  # thumb, index, middle, ring, little
    assert (feedback[:, :3] > 0).mean() > 0.9 and not feedback[:, 3:].any(), feedback.mean(axis=0)
    # The slave's values are the documented mapping of the plant's forces.
    dead, full = 0.1, 3.0
    seen: dict[tuple, list] = {}
    for p in plant:
        seen.setdefault(tuple(p["q"]), []).append(p)
    checked = 0
    for s in states[len(states) // 2:]:
        ps = seen.get(tuple(s["q"]), [])
        if len(ps) != 1:
            continue
        p = ps[0]
        checked += 1
        n = p["contact_normal_n"]
        want = [min(1.0, max(0.0, (n[f] - dead) / (full - dead))) for f in (3, 0, 1, 2, 2)]
        assert np.allclose(s["feedback"], want, atol=1e-12), (s["feedback"], want)
    assert checked > 100, checked


def plant_run(tmp_path: Path, teleopd, name: str, start_q: dict[str, float], seconds: float, stages: str = ""):
    """`teleopd run` with the MuJoCo plant started with the hand at `start_q`."""
    overlay = (ROOT / "config" / "teleopd-mujoco.toml").read_text()
    if stages:
        overlay = overlay.replace('stages = ["master", "link", "slave", "record", "plant"]', f"stages = {stages}")
    overlay = overlay.replace("[run]\n", f'[run]\nduration_s = {seconds}\nipc_namespace = "pytest_{name}"\n')
    overlay = overlay.replace('out_dir = "out/mujoco"', f'out_dir = "{tmp_path / "out"}"')
    arg = ",".join(f"{k}={v!r}" for k, v in start_q.items())
    overlay = overlay.replace('command = [".venv/bin/python", "-m", "telehand.sim.plant"]',
                              f'command = ["{sys.executable}", "-m", "telehand.sim.plant", "--start-q", "{arg}"]')
    cfg = tmp_path / f"{name}.toml"
    cfg.write_text(overlay)
    run = subprocess.run([teleopd, "--config", cfg, "run"], capture_output=True, timeout=120)
    assert run.returncode == 0, run.stderr.decode()[-3000:]
    return read(tmp_path / "out" / "teleopd.mcap"), (tmp_path / "out" / "report.md").read_text(), run.stderr.decode()


def grasp_pose():
    """The slave's grasp pose q_ref for the MuJoCo configuration's object, and the joint limits."""
    import tomllib

    import telehand as th
    from telehand.sim.plant import slave_object

    slave = {**tomllib.loads((ROOT / "config" / "teleopd.toml").read_text())["slave"],
             **tomllib.loads((ROOT / "config" / "teleopd-mujoco.toml").read_text()).get("slave", {})}
    _, model = slave_object(slave["shape"], slave["size_m"], slave.get("grasp_inset_m", 0.0))
    hand = th.Model.from_urdf(th.ALLEGRO_URDF)
    by_shape = slave.get("grasp", "tripod") == "by-shape"
    spec = th.Grasp.for_shape_spec(model) if by_shape else th.Grasp.tripod_spec(model)
    return np.array(th.Grasp.build(hand, spec).q_ref), slave


def test_safe_start_refuses_a_hand_far_from_the_start_pose(tmp_path, teleopd):
    q_ref, slave = grasp_pose()
    bound = slave["start_max_error_rad"]
    # The index and middle fingers open (proximal joints at -0.15 rad, within
    # their limits): the middle one is 0.98 rad from where the grasp wants it.
    far = {"joint_1": -0.15, "joint_5": -0.15}
    m, report, log = plant_run(tmp_path, teleopd, "refuse", far, 5.0)
    commands, plant = m["telehand/slave/hand_command"], m["telehand/plant/state"]
    assert len(commands) > 500
    stamps = np.array([p["header"]["stamp_ns"] for p in plant])
    deviation = np.array([np.abs(np.array(p["q"]) - q_ref).max() for p in plant])
    # While the measured hand is far from the start pose, not one torque is
    # commanded. (A limp finger may sag toward it; then it may start.)
    refused = 0
    for c in commands:
        k = np.searchsorted(stamps, c["header"]["stamp_ns"], side="right") - 1
        if k >= 0 and deviation[max(0, k - 5):k + 1].min() > bound + 0.02:
            refused += 1
            assert not any(c["tau"]) and c["mode"] == 2, "a hand far from the start pose was commanded"
    assert refused > 300, refused
    # It says which joint and how far: the log, the statistics, the report.
    blocked = [s for s in m["telehand/stats"] if s["stage"] == 2 and s["start_blocked_joint"]]
    assert blocked, "the slave's statistics never said why it waits"
    s = blocked[0]
    k = np.searchsorted(stamps, s["header"]["stamp_ns"]) - 1
    worst = int(np.abs(np.array(plant[k]["q"]) - q_ref).argmax())
    assert s["start_blocked_joint"] == worst + 1, (s, worst)
    assert abs(s["start_blocked_rad"] - deviation[k]) < 0.02 and s["start_blocked_rad"] > bound, (s, deviation[k])
    assert f"not starting: measured joint joint_{worst}" in log
    if not any(c["tau"] for c in commands):
        assert "Safe start" in report and f"joint_{worst}" in report, report


def test_safe_start_ramps_from_the_measured_pose(tmp_path, teleopd):
    q_ref, slave = grasp_pose()
    # The index and middle fingers 0.4 rad more open than the grasp: within
    # the bound, so it starts. No operator: the controller's own reference
    # stays the grasp pose, so the ramp alone moves the reference.
    start = {f"joint_{j}": float(q_ref[j] - 0.4) for j in (1, 2, 5, 6)}
    m, report, _ = plant_run(tmp_path, teleopd, "ramp", start, 4.0, stages='["slave", "record", "plant"]')
    commands, plant = m["telehand/slave/hand_command"], m["telehand/plant/state"]
    active = [c for c in commands if any(c["tau"])]
    assert active, "the slave never started"
    first = active[0]
    # The first reference is a measured pose of the plant, bit for bit.
    assert tuple(first["q_des"]) in {tuple(p["q"]) for p in plant}, "the first reference is not the measured pose"
    q0 = np.array(first["q_des"])
    assert np.abs(q0 - q_ref).max() > 0.35
    # Then it follows a smoothstep from there to the grasp over slave.start_ramp_s:
    # q_des = q0 + w (q_ref − q0), w = 3x² − 2x³, x = t / T, for one w on every
    # joint, evaluated at the controller's last step (at most 3 ms before the
    # command; the ramp began up to 2 ms before the first command, which goes
    # out every third 1 kHz tick).
    ramp_s = slave["start_ramp_s"]
    t0 = first["header"]["stamp_ns"]
    gap = q_ref - q0
    k = int(np.abs(gap).argmax())

    def w(t: float) -> float:
        x = min(max(t / ramp_s, 0.0), 1.0)
        return x * x * (3 - 2 * x)

    checked = 0
    for c in active:
        t = (c["header"]["stamp_ns"] - t0) * 1e-9
        if t > ramp_s + 0.1:
            break
        q = np.array(c["q_des"])
        implied = (q[k] - q0[k]) / gap[k]
        assert np.allclose(q, q0 + implied * gap, atol=1e-9), f"not one blend on every joint at t = {t:.3f} s"
        assert w(t - 0.0035) - 1e-9 <= implied <= w(t + 0.0025) + 1e-9, (t, implied, w(t - 0.0035), w(t + 0.0025))
        checked += 1
    # Commands go out at a third of 1 kHz: most of the ramp's (and of the
    # 0.1 s after it) are checked, whatever slave.start_ramp_s the
    # configuration sets (config/teleopd-mujoco.toml: 0.25 s).
    assert checked > 0.65 * (ramp_s + 0.1) * 1000 / 3, (checked, ramp_s)
    last = np.array(active[-1]["q_des"])
    assert np.abs(last - q_ref).max() < 1e-9, "the reference ends at the grasp"
    assert "Safe start" not in report
