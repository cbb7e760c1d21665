"""A teleoperation run, watched: renders a teleopd recording as a video.

    python -m telehand.view out/teleopd.mcap --out run.gif
    python -m telehand.view out/teleopd.mcap --out run.mp4 --still frame.png

The hand is MuJoCo's import of the URDF the recording carries (its
attachment, or ``/robot_description``), posed at the recorded joint angles
(``telehand/slave/hand_state``); the object is the recorded ``object``
frame with the shape of the recording's scene entity (``telehand/scene``),
and the goal the robot follows (the ``goal_predicted`` frame) is drawn as a
translucent ghost of it. Underneath, a strip plots the operator's rotation
(the synthetic operator's truth mirrored into the hand's frame, else the
master's estimate) against the robot's object, per axis, with a cursor at
the frame's time. See :mod:`telehand` (crates/teleopd/src/foxglove.rs) for
the recorded frames.

Rendering is MuJoCo's offscreen renderer, headless: the OpenGL platform is
chosen by :func:`telehand.sim.render.choose_gl_backend` (MUJOCO_GL: egl,
then osmesa; a clear error if neither works). GIF is written with Pillow
(one palette for the whole video, no dithering: small files); MP4 needs
``ffmpeg`` on PATH.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._telehand import TelehandError

TF = "telehand/tf"
SCENE = "telehand/scene"
HAND_STATE = "telehand/slave/hand_state"
GLOVE = "telehand/master/glove"
INTENT_TX = "telehand/master/intent"
DESCRIPTION = "/robot_description"
GHOST_FRAME = "goal_predicted"

HAND_RGBA = (0.5, 0.5, 0.55, 1.0)
BACKGROUND = (0.96, 0.96, 0.96)


class ViewError(TelehandError):
    """A recording that cannot be rendered, or no way to render or write it;
    the message names the file and the problem."""


@dataclass
class Replay:
    """What a recording holds for the video (times in s from its first hand state)."""

    urdf: str
    joint_names: list[str]  # HandState.q order
    shape: str  # cube | sphere | cylinder
    extent: np.ndarray  # the entity's size (m): edges, diameters, or (2r, 2r, height)
    color: tuple[float, float, float, float]
    t: np.ndarray  # (n,) hand-state times
    q: np.ndarray  # (n, joints)
    object: np.ndarray  # (n, 7): position, quaternion (x, y, z, w)
    goal: np.ndarray  # (n, 7)
    object_rotation: np.ndarray  # (n, 3) rad, hand frame
    operator_t: np.ndarray
    operator: np.ndarray  # (m, 3) rad, hand frame
    operator_label: str


def _pose(t: dict) -> list[float]:
    return [t["translation"][k] for k in "xyz"] + [t["rotation"][k] for k in "xyzw"]


def load(path: str | Path) -> Replay:
    """Reads `path` (a finished MCAP file, or a part a killed recorder left)."""
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    path = Path(path)
    try:
        f = open(path, "rb")
    except OSError as e:
        raise ViewError(f"{path}: cannot read: {e.strerror}") from None
    urdf = None
    entities: dict[str, dict] = {}
    frames: dict[int, tuple[list[float], list[float]]] = {}
    states: list[dict] = []
    glove: list[dict] = []
    intents: list[dict] = []
    try:
        with f:
            reader = make_reader(f)
            try:
                for a in reader.iter_attachments():
                    if a.name.endswith(".urdf") and urdf is None:
                        urdf = bytes(a.data).decode()
            except McapError:
                pass  # no summary (a cut recording): the message below still has it
            for _, channel, message in reader.iter_messages(
                topics=[TF, SCENE, HAND_STATE, GLOVE, INTENT_TX, DESCRIPTION], log_time_order=False
            ):
                body = json.loads(message.data)
                if channel.topic == TF:
                    by_child = {t["child_frame_id"]: t for t in body["transforms"]}
                    if "object" in by_child and GHOST_FRAME in by_child:
                        ts = body["transforms"][0]["timestamp"]
                        frames[ts["sec"] * 1_000_000_000 + ts["nsec"]] = (
                            _pose(by_child["object"]), _pose(by_child[GHOST_FRAME]))
                elif channel.topic == SCENE:
                    entities.update({e["id"]: e for e in body["entities"]})
                elif channel.topic == HAND_STATE:
                    states.append(body)
                elif channel.topic == GLOVE:
                    glove.append(body)
                elif channel.topic == INTENT_TX:
                    intents.append(body)
                elif channel.topic == DESCRIPTION and urdf is None:
                    urdf = body["data"]
    except (McapError, ValueError, KeyError) as e:
        raise ViewError(f"{path}: not a readable telehand recording: {e}") from None
    if urdf is None:
        raise ViewError(f"{path}: holds no URDF (no .urdf attachment, no {DESCRIPTION}): "
                        "recorded by a teleopd without the hand scene?")
    if not frames or "object" not in entities:
        raise ViewError(f"{path}: no {TF} frames or {SCENE} object: recorded by a teleopd without the hand scene?")
    states = [s for s in states if s["header"]["stamp_ns"] in frames]
    if len(states) < 2:
        raise ViewError(f"{path}: fewer than two hand states with frames")
    states.sort(key=lambda s: s["header"]["stamp_ns"])

    import telehand as th

    joint_names = th.Model.from_urdf_string(urdf).joint_names
    stamps = np.array([s["header"]["stamp_ns"] for s in states], dtype=np.int64)
    t0 = stamps[0]
    ent = entities["object"]
    shape, prims = next((k, ent[k]) for k in ("cubes", "spheres", "cylinders") if ent[k])
    size = prims[0]["size"]
    c = prims[0]["color"]
    truth = [g for g in glove if g["has_truth"]]
    if truth:
        # The synthetic operator's own rotation, mirrored across the
        # sagittal plane into the right hand's frame (x and z flip).
        op_t = np.array([g["header"]["stamp_ns"] for g in truth], dtype=np.int64)
        op = np.array([[-g["truth_rotation"][0], g["truth_rotation"][1], -g["truth_rotation"][2]] for g in truth])
        label = "operator (truth)"
    else:
        op_t = np.array([i["header"]["stamp_ns"] for i in intents], dtype=np.int64)
        op = np.array([i["theta"] for i in intents]) if intents else np.zeros((0, 3))
        label = "operator (estimated)"
    return Replay(
        urdf=urdf,
        joint_names=list(joint_names),
        shape={"cubes": "cube", "spheres": "sphere", "cylinders": "cylinder"}[shape],
        extent=np.array([size["x"], size["y"], size["z"]]),
        color=(c["r"], c["g"], c["b"], c["a"]),
        t=(stamps - t0) * 1e-9,
        q=np.array([s["q"] for s in states]),
        object=np.array([frames[int(s)][0] for s in stamps]),
        goal=np.array([frames[int(s)][1] for s in stamps]),
        object_rotation=np.array([s["object_rotation"] for s in states]),
        operator_t=(op_t - t0) * 1e-9,
        operator=op.reshape(-1, 3),
        operator_label=label,
    )


class Renderer:
    """The recording's hand, object and ghost in MuJoCo, rendered offscreen."""

    def __init__(self, replay: Replay, width: int, height: int) -> None:
        from .sim.render import choose_gl_backend

        choose_gl_backend()
        import mujoco

        self.mujoco = mujoco
        spec = mujoco.MjSpec.from_string(replay.urdf)
        # Nothing collides here (kinematics only): keep the geoms MuJoCo's
        # URDF import would discard as visual-only.
        spec.compiler.discardvisual = False
        spec.visual.global_.offwidth = width
        spec.visual.global_.offheight = height
        spec.option.gravity = (0, 0, 0)
        for g in spec.geoms:
            g.rgba = HAND_RGBA
            g.contype = 0
            g.conaffinity = 0
        spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                         builtin=mujoco.mjtBuiltin.mjBUILTIN_FLAT, rgb1=BACKGROUND, rgb2=BACKGROUND,
                         width=16, height=16)
        for name, rgba in (("object", replay.color), ("ghost", (0.2, 0.85, 0.3, 0.35))):
            body = spec.worldbody.add_body(name=name, mocap=True)
            g = body.add_geom(name=f"{name}_geom", rgba=rgba, contype=0, conaffinity=0)
            e = replay.extent
            if replay.shape == "cube":
                g.type, g.size = mujoco.mjtGeom.mjGEOM_BOX, e / 2
            elif replay.shape == "sphere":
                g.type, g.size = mujoco.mjtGeom.mjGEOM_SPHERE, (e[0] / 2, 0, 0)
            else:
                g.type, g.size = mujoco.mjtGeom.mjGEOM_CYLINDER, (e[0] / 2, e[2] / 2, 0)
        spec.worldbody.add_light(pos=(0.4, -0.2, 0.5), dir=(-0.6, 0.3, -0.8), diffuse=(0.7, 0.7, 0.7))
        try:
            self.model = spec.compile()
        except Exception as e:  # mujoco's own error type
            raise ViewError(f"the recording's URDF does not load in MuJoCo: {e}") from None
        self.data = mujoco.MjData(self.model)
        self.qpos = np.array([self.model.jnt_qposadr[self.model.joint(n).id] for n in replay.joint_names])
        self.mocap = {n: int(self.model.body(n).mocapid[0]) for n in ("object", "ghost")}
        self.renderer = mujoco.Renderer(self.model, height, width)
        self.camera = mujoco.MjvCamera()
        # Between the palm and the object, from the thumb's side, a little above.
        self.camera.lookat[:] = 0.5 * replay.object[0, :3] + np.array([0.0, 0.0, 0.03])
        self.camera.distance = 0.33
        self.camera.azimuth = 120.0
        self.camera.elevation = -20.0

    def frame(self, q: np.ndarray, obj: np.ndarray, ghost: np.ndarray) -> np.ndarray:
        d = self.data
        d.qpos[self.qpos] = q
        for name, pose in (("object", obj), ("ghost", ghost)):
            k = self.mocap[name]
            d.mocap_pos[k] = pose[:3]
            d.mocap_quat[k] = (pose[6], pose[3], pose[4], pose[5])
        self.mujoco.mj_kinematics(self.model, d)
        self.renderer.update_scene(d, camera=self.camera)
        return self.renderer.render().copy()

    def close(self) -> None:
        self.renderer.close()


def plot_strip(replay: Replay, width: int, height: int, start: float, end: float):
    """The strip under the video: operator vs object angle per axis over
    [start, end]. Returns the image and a function from time to pixel column."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width / 100, height / 100), dpi=100)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0.09, 0.2, 0.89, 0.72))
    colours = ("#d62728", "#2ca02c", "#1f77b4")
    for k, (axis, c) in enumerate(zip("xyz", colours)):
        m = (replay.t >= start) & (replay.t <= end)
        ax.plot(replay.t[m], replay.object_rotation[m, k], color=c, lw=1.2, label=f"object {axis}")
        if len(replay.operator):
            mo = (replay.operator_t >= start) & (replay.operator_t <= end)
            ax.plot(replay.operator_t[mo], replay.operator[mo, k], color=c, lw=0.9, ls="--")
    ax.set_xlim(start, end)
    ax.tick_params(labelsize=6, length=2, pad=1)
    ax.set_ylabel("rad", fontsize=6, labelpad=1)
    ax.set_title(f"solid: robot's object, dashed: {replay.operator_label}; x red, y green, z blue",
                 fontsize=6, pad=2)
    canvas.draw()
    img = np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
    x0, x1 = (ax.transData.transform([(start, 0.0), (end, 0.0)])[:, 0])
    y0, y1 = ax.get_window_extent().y0, ax.get_window_extent().y1
    rows = (int(height - y1), int(height - y0))

    def column(t: float) -> int:
        return int(round(x0 + (x1 - x0) * (t - start) / max(end - start, 1e-9)))

    return img, column, rows


def render(replay: Replay, fps: float = 10.0, speed: float = 2.0, width: int = 360, height: int = 270,
           strip_height: int = 90, start: float = 0.0, duration: float | None = None) -> list[np.ndarray]:
    """RGB frames (height + strip_height) x width of [start, start + duration]
    of the run, `speed` times real time, `fps` frames a second."""
    end = replay.t[-1] if duration is None else min(replay.t[-1], start + duration)
    if end <= start:
        raise ViewError(f"nothing to render between {start} s and {end} s (the run is {replay.t[-1]:.1f} s)")
    from PIL import Image, ImageDraw

    strip, column, (r0, r1) = plot_strip(replay, width, strip_height, start, end)
    scene = Renderer(replay, width, height)
    frames = []
    try:
        for t in np.arange(start, end, speed / fps):
            i = min(int(np.searchsorted(replay.t, t, side="right")) - 1, len(replay.t) - 1)
            i = max(i, 0)
            top = scene.frame(replay.q[i], replay.object[i], replay.goal[i])
            im = Image.fromarray(top)
            ImageDraw.Draw(im).text((6, 4), f"t = {replay.t[i]:5.1f} s   green ghost: the goal", fill=(40, 40, 40))
            bottom = strip.copy()
            x = column(replay.t[i])
            bottom[r0:r1, max(x - 1, 0):x + 1] = (60, 60, 60)
            frames.append(np.vstack([np.asarray(im), bottom]))
    finally:
        scene.close()
    return frames


def write_gif(frames: list[np.ndarray], path: Path, fps: float, colors: int = 48) -> None:
    """One palette for every frame, no dithering: Pillow then stores only
    what changes from frame to frame, and that compresses well."""
    from PIL import Image

    sample = np.concatenate(frames[:: max(1, len(frames) // 8)], axis=0)
    palette = Image.fromarray(sample).quantize(colors=colors, method=Image.Quantize.MEDIANCUT,
                                               dither=Image.Dither.NONE)
    images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0)


def write_mp4(frames: list[np.ndarray], path: Path, fps: float) -> None:
    ffmpeg = shutil.which("ffmpeg")
    if ffmpeg is None:
        raise ViewError(f"{path}: writing MP4 needs ffmpeg on PATH (Debian: apt-get install ffmpeg); "
                        "a .gif needs only Pillow")
    h, w, _ = frames[0].shape
    cmd = [ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}",
           "-r", f"{fps}", "-i", "-", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "30",
           "-movflags", "+faststart", str(path)]
    done = subprocess.run(cmd, input=b"".join(f.tobytes() for f in frames), capture_output=True)
    if done.returncode != 0:
        raise ViewError(f"{path}: ffmpeg failed: {done.stderr.decode().strip()}")


def write(frames: list[np.ndarray], path: str | Path, fps: float, colors: int = 48) -> Path:
    """Writes `frames` as GIF (a palette of `colors`) or MP4, by `path`'s suffix."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ViewError(f"{path}: the video is written as .gif or .mp4, not {suffix or 'no suffix'}")
    path.parent.mkdir(parents=True, exist_ok=True)
    if suffix == ".gif":
        write_gif(frames, path, fps, colors)
    else:
        write_mp4(frames, path, fps)
    return path


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m telehand.view", description=__doc__.split("\n\n")[0])
    p.add_argument("recording", help="a teleopd MCAP recording (e.g. out/teleopd.mcap)")
    p.add_argument("--out", required=True, help="the video: .gif (Pillow) or .mp4 (ffmpeg)")
    p.add_argument("--fps", type=float, default=10.0, help="frames per second of the video (default 10)")
    p.add_argument("--speed", type=float, default=2.0, help="times real time (default 2)")
    p.add_argument("--width", type=int, default=360)
    p.add_argument("--height", type=int, default=270, help="of the 3D view; the plot strip is 90 px below it")
    p.add_argument("--start", type=float, default=0.0, help="from this many seconds into the run")
    p.add_argument("--duration", type=float, default=None, help="this many seconds of the run (default: to its end)")
    p.add_argument("--colors", type=int, default=48, help="GIF palette size (default 48; fewer: smaller file)")
    p.add_argument("--still", type=Path, default=None, help="also write one frame as PNG")
    p.add_argument("--still-at", type=float, default=None, help="the still's time in the run (s; default: the middle)")
    a = p.parse_args(argv)
    try:
        from .sim.render import RendererUnavailable

        replay = load(a.recording)
        try:
            frames = render(replay, a.fps, a.speed, a.width, a.height, start=a.start, duration=a.duration)
        except RendererUnavailable as e:
            raise ViewError(str(e)) from None
        out = write(frames, a.out, a.fps, a.colors)
        print(f"{out}: {len(frames)} frames, {out.stat().st_size / 1024:.0f} kB "
              f"({replay.t[-1]:.1f} s of {a.recording} at {a.speed:g}x)")
        if a.still is not None:
            from PIL import Image

            end = replay.t[-1] if a.duration is None else min(replay.t[-1], a.start + a.duration)
            at = a.still_at if a.still_at is not None else (a.start + end) / 2
            k = min(int(round((at - a.start) * a.fps / a.speed)), len(frames) - 1)
            a.still.parent.mkdir(parents=True, exist_ok=True)
            Image.fromarray(frames[max(k, 0)]).save(a.still, optimize=True)
            print(f"{a.still}: the frame at {at:.1f} s")
    except ViewError as e:
        print(f"telehand.view: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
