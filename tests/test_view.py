"""`python -m telehand.view`: a `teleopd sim` recording rendered headless
with MuJoCo (the OpenGL platform chosen by the module itself), read back
with Pillow; and the errors it gives for what it cannot render or write."""

import io
import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from telehand import view


def record(teleopd, tmp_path, seconds="2"):
    out = tmp_path / "sim.mcap"
    done = subprocess.run([teleopd, "--duration", seconds, "sim", "--record", out], capture_output=True, timeout=120)
    assert done.returncode == 0, done.stderr.decode()
    return out


def test_a_recording_becomes_a_gif_and_a_still(teleopd, tmp_path):
    rec = record(teleopd, tmp_path)
    gif, png = tmp_path / "run.gif", tmp_path / "frame.png"
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}  # the module chooses
    done = subprocess.run(
        [sys.executable, "-m", "telehand.view", rec, "--out", gif, "--fps", "5", "--speed", "1",
         "--still", png, "--still-at", "1.0"], capture_output=True, text=True, timeout=300, env=env)
    if "MuJoCo cannot render offscreen here" in done.stderr:
        pytest.skip(done.stderr.strip())
    assert done.returncode == 0, done.stderr
    im = Image.open(gif)
    assert im.n_frames == 10 and im.size == (360, 360)  # 2 s at 5 frames/s; 270 px of 3D, 90 of strip
    frames = []
    for k in range(im.n_frames):
        im.seek(k)
        frames.append(np.asarray(im.convert("RGB")).astype(int))
    top = [f[:270] for f in frames]
    # the hand and object move: later frames differ from the first
    assert sum(np.abs(t - top[0]).sum() > 0 for t in top[1:]) >= 5
    # the object (blue) and its ghost (green) are the only coloured things
    # in the 3D view (the hand and the background are grey)
    coloured = [((t.max(axis=2) - t.min(axis=2)) > 30).sum() for t in top]
    assert min(coloured) > 2000, coloured
    still = np.asarray(Image.open(png).convert("RGB")).astype(int)
    assert still.shape == (360, 360, 3)
    assert np.abs(still[:270] - top[5]).mean() < 8  # the frame at 1.0 s (the GIF's palette aside)


def test_what_it_cannot_render_is_said(tmp_path, monkeypatch):
    with pytest.raises(view.ViewError, match="nowhere.mcap: cannot read"):
        view.load(tmp_path / "nowhere.mcap")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all")
    with pytest.raises(view.ViewError, match="junk.mcap"):
        view.load(junk)
    # an MCAP without the hand scene (another program's recording)
    from mcap.writer import Writer

    other = tmp_path / "other.mcap"
    with open(other, "wb") as f:
        w = Writer(f)
        w.start()
        s = w.register_schema("x", "jsonschema", b"{}")
        c = w.register_channel("x", "json", s)
        w.add_message(c, log_time=1, publish_time=1, data=b"{}")
        w.finish()
    with pytest.raises(view.ViewError, match="other.mcap: holds no URDF"):
        view.load(other)
    frames = [np.zeros((4, 4, 3), np.uint8)] * 2
    with pytest.raises(view.ViewError, match="run.avi: the video is written as .gif or .mp4"):
        view.write(frames, tmp_path / "run.avi", 10)
    monkeypatch.setattr(view.shutil, "which", lambda _: None)
    with pytest.raises(view.ViewError, match="needs ffmpeg on PATH"):
        view.write(frames, tmp_path / "run.mp4", 10)


def test_no_usable_gl_platform_is_a_clear_error():
    """MUJOCO_GL set to a platform that cannot work: the module names it and
    why, instead of failing inside OpenGL."""
    code = "from telehand.sim.render import choose_gl_backend\nchoose_gl_backend()\n"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          env={**os.environ, "MUJOCO_GL": "no-such-platform"})
    assert done.returncode != 0
    assert "RendererUnavailable" in done.stderr and "MUJOCO_GL=no-such-platform" in done.stderr, done.stderr
