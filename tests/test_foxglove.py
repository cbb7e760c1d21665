"""What Foxglove's 3D panel and the shipped layout get from a recording
(`teleopd sim --record`, the same recorder the daemon's record stage runs),
read by the Python `mcap` reader: the hand's link frames against
Pinocchio's forward kinematics, the object's shape, the layout's topics and
paths against the recording's channels and messages. The multi-process
recording gets the same checks in test_teleopd_mcap.py."""

import copy
import json
import subprocess

import pytest

from recording_checks import LAYOUT, check_frames, check_layout, read


def sim_recording(teleopd, tmp_path, overlay: str = "") -> dict:
    out = tmp_path / "sim.mcap"
    args = [teleopd, "--duration", "3", "sim", "--record", out]
    if overlay:
        cfg = tmp_path / "overlay.toml"
        cfg.write_text(overlay)
        args = [teleopd, "--config", cfg] + args[1:]
    done = subprocess.run(args, capture_output=True, timeout=120)
    assert done.returncode == 0, done.stderr.decode()
    return read(out)


@pytest.mark.parametrize(
    "shape,size", [("cube", 0.055), ("cylinder", 0.06), ("sphere", 0.065)]
)
def test_link_frames_equal_pinocchio_and_the_scene_holds_the_object(teleopd, tmp_path, shape, size):
    overlay = "" if shape == "cube" else f'[slave]\nshape = "{shape}"\nsize_m = {size}\n'
    rec = sim_recording(teleopd, tmp_path, overlay)
    steps = check_frames(rec, shape, size)
    assert steps == 300  # 3 s of hand states at slave.state_rate_hz = 100
    # the goal frames move with the operator's intents (not left at the grasp)
    goals = {json.dumps(next(t["rotation"] for t in m["transforms"] if t["child_frame_id"] == "goal_predicted"))
             for m in rec["messages"]["telehand/tf"]}
    assert len(goals) > 100


def test_the_checks_see_a_wrong_frame(teleopd, tmp_path):
    """The frame check is not vacuous: a link 2 nm off, a missing link or a
    hand state without frames fails it."""
    rec = sim_recording(teleopd, tmp_path)
    off = copy.deepcopy(rec)
    t = next(t for t in off["messages"]["telehand/tf"][150]["transforms"] if t["child_frame_id"] == "link_2")
    t["translation"]["z"] += 2e-9
    with pytest.raises(AssertionError):
        check_frames(off)
    gone = copy.deepcopy(rec)
    gone["messages"]["telehand/tf"][10]["transforms"] = [
        t for t in gone["messages"]["telehand/tf"][10]["transforms"] if t["child_frame_id"] != "thumb_tip"]
    with pytest.raises(AssertionError):
        check_frames(gone)
    short = copy.deepcopy(rec)
    del short["messages"]["telehand/tf"][-1]
    with pytest.raises(AssertionError):
        check_frames(short)


def test_the_layout_names_only_recorded_topics(teleopd, tmp_path):
    rec = sim_recording(teleopd, tmp_path)
    check_layout(rec, need_messages=False)
    layout = json.loads(LAYOUT.read_text())
    # and the check fails on a layout that names a topic the recording lacks
    wrong = copy.deepcopy(layout)
    wrong["configById"]["Plot!goal_x"]["paths"][0]["value"] = '"telehand/master/intents".theta[0]'
    with pytest.raises(AssertionError, match="telehand/master/intents"):
        check_layout(rec, need_messages=False, layout=wrong)
    wrong = copy.deepcopy(layout)
    wrong["configById"]["Plot!goal_x"]["paths"][2]["value"] = '"telehand/slave/hand_state".object_rotations[0]'
    with pytest.raises(AssertionError, match="object_rotations"):
        check_layout(rec, need_messages=False, layout=wrong)
