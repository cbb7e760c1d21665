"""Headless rendering: PNG snapshots and MP4 videos through MuJoCo's
offscreen renderer (set MUJOCO_GL=egl or osmesa before importing mujoco),
and matplotlib plots of the object angle when no renderer is available."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def renderer_available() -> bool:
    """Whether MuJoCo can render offscreen here (EGL or OSMesa)."""
    try:
        import mujoco

        m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='1'/></worldbody></mujoco>")
        r = mujoco.Renderer(m, 16, 16)
        r.close()
        return True
    except Exception:
        return False


def _camera(sim):
    import mujoco

    cam = mujoco.MjvCamera()
    cam.lookat[:] = sim.reference[:3, 3]
    cam.distance = 0.32
    cam.azimuth = 150.0
    cam.elevation = -15.0
    return cam


def snapshot(sim, path: str | Path, width: int = 480, height: int = 360) -> Path:
    """Writes the current frame of a :class:`~telehand.sim.loop.Simulation` as PNG."""
    import matplotlib.image
    import mujoco

    r = mujoco.Renderer(sim.scene.model, height, width)
    r.update_scene(sim.data, camera=_camera(sim))
    img = r.render()
    r.close()
    path = Path(path)
    matplotlib.image.imsave(path, img)
    return path


def video(sim, goal_fn, duration: float, path: str | Path, fps: int = 30, width: int = 480, height: int = 360) -> Path:
    """Runs the simulation and writes an MP4 (needs imageio with ffmpeg) or,
    without it, numbered PNG frames in a folder of that name."""
    import mujoco

    r = mujoco.Renderer(sim.scene.model, height, width)
    frames = []
    every = max(1, round(1.0 / (fps * sim.control_dt)))
    n = round(duration / sim.control_dt)
    for k in range(n):
        sim.set_goal(np.asarray(goal_fn(sim.t)))
        sim.tick()
        if k % every == 0:
            r.update_scene(sim.data, camera=_camera(sim))
            frames.append(r.render().copy())
    r.close()
    path = Path(path)
    try:
        import imageio.v3 as iio

        iio.imwrite(path, np.stack(frames), fps=fps)
    except Exception:
        import matplotlib.image

        path = path.with_suffix("")
        os.makedirs(path, exist_ok=True)
        for i, f in enumerate(frames):
            matplotlib.image.imsave(path / f"{i:04d}.png", f)
    return path
