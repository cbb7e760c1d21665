"""Headless rendering: PNG snapshots and MP4 videos through MuJoCo's
offscreen renderer, and matplotlib plots of the object angle when no
renderer is available. :func:`choose_gl_backend` picks the OpenGL platform
(MUJOCO_GL: egl, then osmesa) before mujoco is imported."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

#: The headless OpenGL platforms MuJoCo offers, in the order tried.
HEADLESS_BACKENDS = ("egl", "osmesa")

_PROBE = (
    "import mujoco\n"
    "m = mujoco.MjModel.from_xml_string(\"<mujoco><worldbody><geom size='1'/></worldbody></mujoco>\")\n"
    "r = mujoco.Renderer(m, 16, 16); r.render(); r.close()\n"
)


class RendererUnavailable(RuntimeError):
    """No OpenGL platform MuJoCo can render offscreen with."""


def _probe(backend: str) -> str | None:
    """None if MuJoCo renders offscreen with `backend` (in a fresh process:
    MUJOCO_GL is read when mujoco is imported), else why not."""
    env = {**os.environ, "MUJOCO_GL": backend}
    if backend == "osmesa":
        env.setdefault("PYOPENGL_PLATFORM", "osmesa")
    try:
        done = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, timeout=60)
    except subprocess.TimeoutExpired:
        return "timed out"
    if done.returncode == 0:
        return None
    lines = [line for line in done.stderr.strip().splitlines() if line.strip()]
    return lines[-1] if lines else f"exit status {done.returncode}"


def choose_gl_backend() -> str:
    """Sets MUJOCO_GL to an OpenGL platform that renders offscreen here and
    returns it: the one already set if it works, else the first of
    :data:`HEADLESS_BACKENDS` that does. Call before mujoco is imported;
    once it is, the platform it loaded is checked instead. Raises
    :class:`RendererUnavailable` naming each platform tried and why it
    failed."""
    if "mujoco" in sys.modules:
        if renderer_available():
            return os.environ.get("MUJOCO_GL", "default")
        raise RendererUnavailable(
            f"mujoco was imported with MUJOCO_GL={os.environ.get('MUJOCO_GL', '(unset)')}, which cannot render "
            "offscreen; choose the platform before importing mujoco")
    tried = [os.environ["MUJOCO_GL"]] if os.environ.get("MUJOCO_GL") else list(HEADLESS_BACKENDS)
    why = {}
    for backend in tried:
        reason = _probe(backend)
        if reason is None:
            os.environ["MUJOCO_GL"] = backend
            if backend == "osmesa":
                os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
            return backend
        why[backend] = reason
    raise RendererUnavailable(
        "MuJoCo cannot render offscreen here: "
        + "; ".join(f"MUJOCO_GL={b}: {r}" for b, r in why.items())
        + " (EGL needs libEGL and a GPU or Mesa's llvmpipe, e.g. Debian's libegl1 and libgl1-mesa-dri; "
        "OSMesa needs libosmesa6)")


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
