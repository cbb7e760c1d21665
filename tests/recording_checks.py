"""Checks of what a recording gives Foxglove, shared by the tests that make
recordings (`teleopd sim` in test_foxglove.py, the multi-process run in
test_teleopd_mcap.py). Everything is read with the Python `mcap` reader and
checked against references that are not the recorder's code: the URDF file
parsed here, Pinocchio's forward kinematics, the layout file's own paths."""

from __future__ import annotations

import json
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from mcap.reader import make_reader

ROOT = Path(__file__).resolve().parents[1]
HAND_URDF = ROOT / "urdf" / "allegro_hand_right.urdf"
LAYOUT = ROOT / "config" / "foxglove-layout.json"
TF = "telehand/tf"
SCENE = "telehand/scene"
DESCRIPTION = "/robot_description"
HAND_STATE = "telehand/slave/hand_state"
EXTRA_FRAMES = {"object", "goal_estimated", "goal_predicted"}


def read(path: Path) -> dict:
    """Channels, attachments and decoded messages (by topic, in log order)."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None, f"{path}: not finalised"
        channels = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        attachments = {a.name: (a.media_type, bytes(a.data)) for a in reader.iter_attachments()}
        messages: dict[str, list] = {}
        for _, channel, message in reader.iter_messages(log_time_order=True):
            messages.setdefault(channel.topic, []).append(json.loads(message.data))
    return {"channels": channels, "attachments": attachments, "messages": messages}


def urdf_tree(text: str) -> tuple[str, list[str], list[tuple[str, str, str]], list[str]]:
    """Root link, links, joints (name, parent, child) and the movable
    joints in q order: depth first from the root, children in file order
    (the order `HandState.q` uses)."""
    root = ET.fromstring(text)
    links = [link.get("name") for link in root.findall("link")]
    joints = [(j.get("name"), j.find("parent").get("link"), j.find("child").get("link"), j.get("type"))
              for j in root.findall("joint")]
    children = {c for _, _, c, _ in joints}
    roots = [link for link in links if link not in children]
    assert len(roots) == 1, roots
    order: list[str] = []

    def visit(link: str) -> None:
        for name, parent, child, kind in joints:
            if parent == link:
                if kind != "fixed":
                    order.append(name)
                visit(child)

    visit(roots[0])
    return roots[0], links, [(n, p, c) for n, p, c, _ in joints], order


def matrix(t: dict) -> np.ndarray:
    """4x4 homogeneous matrix of a foxglove.FrameTransform."""
    x, y, z, w = (t["rotation"][k] for k in "xyzw")
    n = math.sqrt(x * x + y * y + z * z + w * w)
    assert abs(n - 1.0) < 1e-12, f"{t['child_frame_id']}: quaternion norm {n}"
    m = np.eye(4)
    m[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    m[:3, 3] = [t["translation"][k] for k in "xyz"]
    return m


def stamp_ns(t: dict) -> int:
    return t["sec"] * 1_000_000_000 + t["nsec"]


def check_frames(rec: dict, shape: str = "cube", size: float = 0.055) -> int:
    """Every hand state has one FrameTransforms message at its stamp holding
    every URDF joint's parent → child transform (so every link); composed
    from the root, every link's pose equals Pinocchio's forward kinematics
    of the recorded joints to 1e-9; the object frame is the recorded object
    pose. The URDF is attached and on /robot_description; the scene has the
    object's shape. Returns the number of steps checked."""
    import pinocchio as pin

    text = HAND_URDF.read_text()
    assert rec["attachments"][HAND_URDF.name] == ("application/xml", text.encode())
    assert rec["channels"][TF] == "foxglove.FrameTransforms"
    assert rec["channels"][SCENE] == "foxglove.SceneUpdate"
    (description,) = rec["messages"][DESCRIPTION]
    assert description["data"] == text
    root, links, joints, q_order = urdf_tree(text)
    model = pin.buildModelFromUrdf(str(HAND_URDF))
    data = model.createData()
    q_index = [model.joints[model.getJointId(name)].idx_q for name in q_order]
    frame_of = {link: model.getFrameId(link, pin.BODY) for link in links}

    states = {s["header"]["stamp_ns"]: s for s in rec["messages"][HAND_STATE]}
    frames = rec["messages"][TF]
    assert len(frames) == len(states) > 0, (len(frames), len(states))
    want_edges = sorted([(p, c) for _, p, c in joints] + [(root, f) for f in EXTRA_FRAMES])
    worst = 0.0
    for msg in frames:
        ts = msg["transforms"]
        stamps = {stamp_ns(t["timestamp"]) for t in ts}
        assert len(stamps) == 1, stamps
        state = states.pop(stamps.pop())  # each hand state once
        assert sorted((t["parent_frame_id"], t["child_frame_id"]) for t in ts) == want_edges
        present = {root} | {t["child_frame_id"] for t in ts}
        assert set(links) <= present, set(links) - present
        by_child = {t["child_frame_id"]: t for t in ts}

        q = np.zeros(model.nq)
        q[q_index] = state["q"]
        pin.framesForwardKinematics(model, data, q)
        for link in links:
            pose, frame = np.eye(4), link
            while frame != root:
                t = by_child[frame]
                pose = matrix(t) @ pose
                frame = t["parent_frame_id"]
            ref = data.oMf[frame_of[link]]
            err = max(np.abs(pose[:3, :3] - ref.rotation).max(), np.abs(pose[:3, 3] - ref.translation).max())
            worst = max(worst, err)
            assert err < 1e-9, (link, err)
        obj = matrix(by_child["object"])
        assert np.abs(obj[:3, 3] - state["object"]["position"]).max() < 1e-15
        x, y, z, w = state["object"]["orientation"]
        assert np.abs(obj[:3, :3] - matrix({"child_frame_id": "object", "rotation": dict(x=x, y=y, z=z, w=w),
                                            "translation": dict(x=0, y=0, z=0)})[:3, :3]).max() < 1e-12
    assert not states, f"{len(states)} hand states without frames"
    print(f"{len(frames)} steps, {len(links)} links each; worst difference to Pinocchio {worst:.1e}")

    updates = rec["messages"][SCENE]
    entities = {e["id"]: e for e in updates[-1]["entities"]}
    assert set(entities) == EXTRA_FRAMES
    for frame, e in entities.items():
        assert e["frame_id"] == frame and e["frame_locked"]
        prims = {k: e[k] for k in ("cubes", "spheres", "cylinders") if e[k]}
        want = {"cube": "cubes", "sphere": "spheres", "cylinder": "cylinders"}[shape]
        assert list(prims) == [want], prims
        s = prims[want][0]["size"]
        assert abs(s["x"] - size) < 1e-12 and abs(s["z"] - size) < 1e-12, s
    alpha = {f: e[want][0]["color"]["a"] for f, e in entities.items()}
    assert alpha["object"] == 1.0 and alpha["goal_predicted"] < 1.0 and alpha["goal_estimated"] < 1.0  # ghosts
    return len(frames)


_TOPIC = re.compile(r'^(?:"((?:[^"\\]|\\.)*)"|([A-Za-z0-9_/]+))')
_PART = re.compile(r'\{([A-Za-z0-9_.]+)==(-?\d+|true|false|"[^"]*"|\'[^\']*\')\}|\.([A-Za-z0-9_]+)(?:\[(-?\d+)\])?')


def parse_path(path: str) -> tuple[str, list]:
    """A Foxglove message path: its topic (quoted or not) and its parts
    (('filter', field, value) or ('field', name, index or None))."""
    m = _TOPIC.match(path)
    assert m, path
    topic = m.group(1).replace('\\"', '"').replace("\\\\", "\\") if m.group(1) is not None else m.group(2)
    rest, parts = path[m.end():], []
    while rest:
        p = _PART.match(rest)
        assert p, f"cannot read {rest!r} in {path!r}"
        if p.group(1):
            parts.append(("filter", p.group(1), json.loads(p.group(2).replace("'", '"'))))
        else:
            parts.append(("field", p.group(3), None if p.group(4) is None else int(p.group(4))))
        rest = rest[p.end():]
    return topic, parts


def layout_paths(layout: dict) -> tuple[set[str], list[str], set[str]]:
    """Topics the 3D panels show, every plot's message paths, and the frames
    the 3D panels follow or draw a layer in."""
    topics, paths, frames = set(), [], set()
    for key, cfg in layout["configById"].items():
        if key.startswith("3D!"):
            topics |= set(cfg.get("topics", {}))
            frames |= {cfg["followTf"]} | {layer["frameId"] for layer in cfg.get("layers", {}).values() if "frameId" in layer}
        elif key.startswith("Plot!"):
            paths += [p["value"] for p in cfg["paths"]]
        else:
            raise AssertionError(f"{LAYOUT}: panel {key} not checked here")
    return topics, paths, frames


def _resolve(body, parts):
    for kind, name, arg in parts:
        if kind == "filter":
            if body.get(name) != arg:
                return None
            continue
        if not isinstance(body, dict) or name not in body:
            raise AssertionError(f"no field {name} in {sorted(body) if isinstance(body, dict) else body!r}")
        body = body[name]
        if arg is not None:
            body = body[arg]
    return body


def check_layout(rec: dict, need_messages: bool, layout: dict | None = None) -> None:
    """Every topic the shipped layout names is a channel of the recording;
    every plot path reads a number from its messages (where the recording
    has messages on that topic; `need_messages`: it must have them); the
    frames it follows are recorded frames."""
    layout = layout or json.loads(LAYOUT.read_text())
    topics, paths, frames = layout_paths(layout)
    assert paths and topics
    missing = (topics | {parse_path(p)[0] for p in paths}) - set(rec["channels"])
    assert not missing, f"{LAYOUT.name} names topics the recording lacks: {sorted(missing)}"
    recorded_frames = {t["child_frame_id"] for t in rec["messages"][TF][0]["transforms"]} | {
        t["parent_frame_id"] for t in rec["messages"][TF][0]["transforms"]}
    assert frames <= recorded_frames, frames - recorded_frames
    for p in paths:
        topic, parts = parse_path(p)
        bodies = rec["messages"].get(topic, [])
        if not bodies:
            assert not need_messages, f"{p}: no messages on {topic}"
            continue
        values = [v for v in (_resolve(b, parts) for b in bodies) if v is not None]
        assert values, f"{p}: the filter matches no message"
        assert all(isinstance(v, (int, float)) for v in values), (p, values[:3])
