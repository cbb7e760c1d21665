"""ROS 2 interop of the teleopd bridge with a DDS implementation that is not
ours: Eclipse Cyclone DDS (the `cyclonedds` Python package, which speaks the
same RTPS wire protocol and CDR encoding as any ROS 2 node on Cyclone).

The message types are declared here from the ROS 2 interface definitions
(builtin_interfaces/Time, std_msgs/Header, sensor_msgs/JointState, ...); the
DDS type names follow the ROS 2 mapping `pkg::msg::dds_::Type_` and ROS
topic `/a/b` is DDS topic `rt/a/b`.

Discovery stays on loopback: Cyclone is given 127.0.0.1 as its only
interface and peer, with multicast off; teleopd's `dds.networks` is
["127.0.0.1"] (rustdds then announces itself to the localhost SPDP ports).
Each test uses its own DDS domain so concurrent runs do not meet.
"""


import math
import os
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import zlib
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

CYCLONE_LOOPBACK = (
    "<CycloneDDS><Domain Id='any'><General>"
    "<Interfaces><NetworkInterface address='127.0.0.1'/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>"
    "<Peers><Peer address='127.0.0.1'/></Peers></Discovery></Domain></CycloneDDS>"
)
os.environ.setdefault("CYCLONEDDS_URI", CYCLONE_LOOPBACK)

cyclonedds = pytest.importorskip("cyclonedds", reason="pip install cyclonedds (python/requirements-test.txt)")
from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.idl import IdlStruct  # noqa: E402
from cyclonedds.idl.types import float64, int32, sequence, uint8, uint32  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402


# --- ROS 2 message layouts -------------------------------------------------


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
class JointState(IdlStruct, typename="sensor_msgs::msg::dds_::JointState_"):
    header: Header
    name: sequence[str]
    position: sequence[float64]
    velocity: sequence[float64]
    effort: sequence[float64]


@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64
    y: float64
    z: float64


@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64
    y: float64
    z: float64
    w: float64


@dataclass
class Pose(IdlStruct, typename="geometry_msgs::msg::dds_::Pose_"):
    position: Point
    orientation: Quaternion


@dataclass
class PoseStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PoseStamped_"):
    header: Header
    pose: Pose


@dataclass
class MultiArrayDimension(IdlStruct, typename="std_msgs::msg::dds_::MultiArrayDimension_"):
    label: str
    size: uint32
    stride: uint32


@dataclass
class MultiArrayLayout(IdlStruct, typename="std_msgs::msg::dds_::MultiArrayLayout_"):
    dim: sequence[MultiArrayDimension]
    data_offset: uint32


@dataclass
class Float64MultiArray(IdlStruct, typename="std_msgs::msg::dds_::Float64MultiArray_"):
    layout: MultiArrayLayout
    data: sequence[float64]


@dataclass
class KeyValue(IdlStruct, typename="diagnostic_msgs::msg::dds_::KeyValue_"):
    key: str
    value: str


@dataclass
class DiagnosticStatus(IdlStruct, typename="diagnostic_msgs::msg::dds_::DiagnosticStatus_"):
    level: uint8
    name: str
    message: str
    hardware_id: str
    values: sequence[KeyValue]


@dataclass
class DiagnosticArray(IdlStruct, typename="diagnostic_msgs::msg::dds_::DiagnosticArray_"):
    header: Header
    status: sequence[DiagnosticStatus]


# --- helpers ---------------------------------------------------------------

HAND_NAMES = [f"ah_joint{f}{j}" for f in range(4) for j in range(4)]
GLOVE_NAMES = [
    "index_split", "index_bend", "middle_split", "middle_bend", "ring_split", "ring_bend",
    "little_split", "little_bend", "thumb_cmc_abduction", "thumb_cmc_flexion", "thumb_mcp_bend",
]
GLOVE_REFERENCE = [0.0, 0.7, 0.0, 0.7, 0.0, 0.7, 0.0, 0.7, 0.6, 0.35, 0.3]

SENSOR_QOS = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(10),
                 Policy.DataRepresentation(use_cdrv0_representation=True))
RELIABLE_QOS = Qos(Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)), Policy.History.KeepLast(10),
                   Policy.DataRepresentation(use_cdrv0_representation=True))


def teleopd_binary() -> Path:
    exe = os.environ.get("TELEOPD")
    if exe:
        return Path(exe)
    for profile in ("debug", "release"):
        p = ROOT / "target" / profile / "teleopd"
        if p.exists():
            return p
    subprocess.run(["cargo", "build", "-q", "-p", "teleopd"], cwd=ROOT, check=True)
    return ROOT / "target" / "debug" / "teleopd"


def domain_for(test: str) -> int:
    # 0..232 are valid; keep clear of 0 (a developer's ROS 2) and spread by pid.
    return 100 + (os.getpid() * 7 + sum(map(ord, test))) % 120


def write_config(tmp: Path, domain: int, extra_bridge: str = "", stages='["master", "link", "slave"]') -> Path:
    text = (ROOT / "config" / "teleopd.toml").read_text()
    text = text.replace('stages = ["master", "link", "slave", "record"]', f"stages = {stages}")
    text = text.replace('out_dir = "out"', f'out_dir = "{tmp / "out"}"')
    text = text.replace('ipc_namespace = ""', f'ipc_namespace = "pyros{os.getpid() % 100000}d{domain}"')
    text = text.replace("duration_s = 20.0", "duration_s = 0.0")
    text = text.replace("domain_id = 0", f"domain_id = {domain}")
    text = text.replace("[bridge]\n# Start the bridge stage (teleopd bridge) with `teleopd run`.\nenabled = false",
                        "[bridge]\nenabled = true")
    for line in extra_bridge.strip().splitlines():
        key = line.split("=")[0].strip()
        lines = text.splitlines()
        idx = next(i for i, l in enumerate(lines) if l.startswith(key + " ="))
        lines[idx] = line
        text = "\n".join(lines) + "\n"
    path = tmp / "teleopd.toml"
    path.write_text(text)
    return path


class Daemon:
    def __init__(self, config: Path):
        # Output to a file, not a pipe: an unread pipe would fill and stall the stages.
        self.log_path = config.with_suffix(".log")
        self.log = open(self.log_path, "w")
        self.proc = subprocess.Popen([str(teleopd_binary()), "--config", str(config), "run"],
                                     stdout=self.log, stderr=subprocess.STDOUT)

    def stop(self) -> str:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()
        return self.log_path.read_text(errors="replace")


def take_until(readers: dict, want, timeout: float = 30.0, daemon: Daemon | None = None) -> dict:
    got: dict = {k: [] for k in readers}
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for k, r in readers.items():
            got[k].extend(r.take(N=100))
        if want(got):
            return got
        if daemon is not None and daemon.proc.poll() is not None:
            break
        time.sleep(0.02)
    return got


def quat_norm(q) -> float:
    return math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)


# --- tests -----------------------------------------------------------------


def test_cyclonedds_decodes_every_published_topic():
    domain = domain_for("publish")
    with tempfile.TemporaryDirectory() as tmp:
        cfg = write_config(Path(tmp), domain)
        dp = DomainParticipant(domain)
        readers = {
            "joint_states": DataReader(dp, Topic(dp, "rt/telehand/joint_states", JointState), qos=SENSOR_QOS),
            "estimated": DataReader(dp, Topic(dp, "rt/telehand/intent/estimated_pose", PoseStamped), qos=SENSOR_QOS),
            "predicted": DataReader(dp, Topic(dp, "rt/telehand/intent/predicted_pose", PoseStamped), qos=SENSOR_QOS),
            "object": DataReader(dp, Topic(dp, "rt/telehand/object_pose", PoseStamped), qos=SENSOR_QOS),
            "commands": DataReader(dp, Topic(dp, "rt/allegro_hand_position_controller/commands", Float64MultiArray),
                                   qos=RELIABLE_QOS),
            "diagnostics": DataReader(dp, Topic(dp, "rt/diagnostics", DiagnosticArray), qos=RELIABLE_QOS),
        }
        daemon = Daemon(cfg)
        try:
            got = take_until(
                readers,
                lambda g: all(len(v) >= 3 for v in g.values())
                and any(len(d.status) >= 3 for d in g["diagnostics"]),
                daemon=daemon,
            )
        finally:
            log = daemon.stop()
        missing = [k for k, v in got.items() if not v]
        assert not missing, f"nothing received on {missing}; teleopd said:\n{log[-3000:]}"

        js = got["joint_states"][-1]
        assert list(js.name) == HAND_NAMES
        assert len(js.position) == len(js.velocity) == len(js.effort) == 16
        assert all(math.isfinite(x) for x in js.position)
        now = time.time()
        stamp = js.header.stamp.sec + js.header.stamp.nanosec * 1e-9
        assert abs(now - stamp) < 30.0, "JointState stamps are ROS (system) time"

        for key in ("estimated", "predicted", "object"):
            p = got[key][-1]
            assert p.header.frame_id == "base_link"
            assert abs(quat_norm(p.pose.orientation) - 1.0) < 1e-9, key
        # The estimated intent stream arrives in order, 100 Hz apart.
        stamps = [p.header.stamp.sec * 10**9 + p.header.stamp.nanosec for p in got["estimated"]]
        assert stamps == sorted(stamps)

        c = got["commands"][-1]
        assert len(c.data) == 16 and all(math.isfinite(x) for x in c.data)
        assert c.layout.data_offset == 0 and len(c.layout.dim) == 0

        d = next(d for d in reversed(got["diagnostics"]) if len(d.status) >= 3)
        names = {s.name for s in d.status}
        assert {"telehand: master", "telehand: link", "telehand: slave"} <= names, names
        master = next(s for s in d.status if s.name == "telehand: master")
        values = {kv.key: kv.value for kv in master.values}
        assert int(values["iterations"]) > 0
        assert master.level in (0, 1)


def glove_message(t: float, stamp_ns: int, amplitude: float) -> JointState:
    pos = list(GLOVE_REFERENCE)
    for k in (1, 3, 5):  # index, middle, ring bend
        pos[k] += amplitude * math.sin(2 * math.pi * 0.5 * t)
    return JointState(
        header=Header(stamp=Time(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9), frame_id=""),
        name=GLOVE_NAMES, position=pos, velocity=[], effort=[],
    )


def test_cyclonedds_glove_tracker_and_hand_drive_telehand():
    """A Cyclone publisher is the glove driver, the object tracker and the
    real hand's joint-state broadcaster; telehand's published intent,
    object pose and joint states show it consumed each."""
    domain = domain_for("subscribe")
    with tempfile.TemporaryDirectory() as tmp:
        cfg = write_config(Path(tmp), domain, extra_bridge="""
glove_source = "ros"
tracker_input = true
hand_input = true
""")
        dp = DomainParticipant(domain)
        glove_w = DataWriter(dp, Topic(dp, "rt/glove/joint_states", JointState), qos=SENSOR_QOS)
        tracker_w = DataWriter(dp, Topic(dp, "rt/object_tracker/pose", PoseStamped), qos=SENSOR_QOS)
        hand_w = DataWriter(dp, Topic(dp, "rt/joint_states", JointState), qos=SENSOR_QOS)
        readers = {
            "estimated": DataReader(dp, Topic(dp, "rt/telehand/intent/estimated_pose", PoseStamped), qos=SENSOR_QOS),
            "object": DataReader(dp, Topic(dp, "rt/telehand/object_pose", PoseStamped), qos=SENSOR_QOS),
            "joint_states": DataReader(dp, Topic(dp, "rt/telehand/joint_states", JointState), qos=SENSOR_QOS),
        }
        # The real hand reports its joints in reverse order: telehand reads by name.
        hand_q = [0.01 * (i + 1) for i in range(16)]
        hand_msg = JointState(header=Header(stamp=Time(0, 0), frame_id=""), name=list(reversed(HAND_NAMES)),
                              position=list(reversed(hand_q)), velocity=[0.0] * 16, effort=[0.0] * 16)
        # 30 degrees about z.
        tracked = Pose(position=Point(0.01, 0.02, 0.03),
                       orientation=Quaternion(0.0, 0.0, math.sin(math.pi / 12), math.cos(math.pi / 12)))
        daemon = Daemon(cfg)
        sent_stamps: list[int] = []
        got = {k: [] for k in readers}
        try:
            t0 = time.monotonic()
            deadline = t0 + 40.0
            while time.monotonic() < deadline and daemon.proc.poll() is None:
                t = time.monotonic() - t0
                stamp = time.time_ns()
                glove_w.write(glove_message(t, stamp, 0.0 if t < 1.0 else 0.25))
                sent_stamps.append(stamp)
                now = Time(sec=stamp // 10**9, nanosec=stamp % 10**9)
                tracker_w.write(PoseStamped(header=Header(stamp=now, frame_id="camera"), pose=tracked))
                hand_msg.header.stamp = now
                hand_w.write(hand_msg)
                for k, r in readers.items():
                    got[k].extend(r.take(N=100))
                moved = [p for p in got["estimated"] if abs(p.pose.orientation.w) < 0.9999]
                if len(moved) >= 5 and got["object"] and got["joint_states"] and t > 2.0:
                    obj_ok = any(abs(p.pose.orientation.z - tracked.orientation.z) < 1e-12 for p in got["object"])
                    js_ok = any(list(j.position) == hand_q for j in got["joint_states"])
                    if obj_ok and js_ok:
                        break
                time.sleep(0.01)
        finally:
            log = daemon.stop()
        assert got["estimated"], f"no intent from the ROS 2 glove; teleopd said:\n{log[-3000:]}"
        moved = [p for p in got["estimated"] if abs(p.pose.orientation.w) < 0.9999]
        assert moved, "the glove moved but the estimated goal pose did not"
        # Each intent is stamped with the glove sample it derives from.
        sent = set(sent_stamps)
        est = [p.header.stamp.sec * 10**9 + p.header.stamp.nanosec for p in got["estimated"]]
        near = sum(1 for s in est if min(abs(s - x) for x in sent) < 1_000_000)
        assert near >= len(est) * 0.9, (near, len(est))
        assert any(abs(p.pose.orientation.z - tracked.orientation.z) < 1e-12 and
                   abs(p.pose.position.y - 0.02) < 1e-12 for p in got["object"]), "tracker pose not reported"
        assert any(list(j.position) == hand_q for j in got["joint_states"]), "real hand's joints not reported"


# Wonik's allegro_hand_ros2 (Allegro V4): finger 0 is the thumb, then index,
# middle, ring; telehand's URDF has index (joint_0..3), middle, ring, thumb
# (joint_12..15). WONIK_TO_URDF[k] = the URDF joint at command position k.
WONIK_TO_URDF = [12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]


def urdf_limits() -> dict[str, tuple[float, float]]:
    import xml.etree.ElementTree as ET
    root = ET.parse(ROOT / "urdf" / "allegro_hand_right.urdf").getroot()
    return {j.get("name"): (float(j.find("limit").get("lower")), float(j.find("limit").get("upper")))
            for j in root.iter("joint") if j.get("type") == "revolute"}


def test_joint_states_and_commands_are_in_woniks_thumb_first_order():
    """A Cyclone subscriber in the Wonik driver's place: ah_joint00..03 must
    carry telehand's thumb (URDF joint_12..15, as recorded in the MCAP),
    and the command array must be in the position controller's order."""
    from mcap.reader import make_reader

    domain = domain_for("wonik")
    with tempfile.TemporaryDirectory() as tmp:
        cfg = write_config(Path(tmp), domain, stages='["master", "link", "slave", "record"]')
        dp = DomainParticipant(domain)
        readers = {
            "joint_states": DataReader(dp, Topic(dp, "rt/telehand/joint_states", JointState), qos=SENSOR_QOS),
            "commands": DataReader(dp, Topic(dp, "rt/allegro_hand_position_controller/commands", Float64MultiArray),
                                   qos=RELIABLE_QOS),
        }
        daemon = Daemon(cfg)
        try:
            got = take_until(readers, lambda g: all(len(v) >= 20 for v in g.values()), daemon=daemon)
        finally:
            log = daemon.stop()
        assert all(got.values()), f"nothing received; teleopd said:\n{log[-3000:]}"
        recorded = {"telehand/slave/hand_command": [], "telehand/slave/hand_state": []}
        with open(Path(tmp) / "out" / "teleopd.mcap", "rb") as f:
            import json
            for _, channel, message in make_reader(f).iter_messages(topics=list(recorded)):
                recorded[channel.topic].append(json.loads(message.data))
    q_des = {tuple(c["q_des"]) for c in recorded["telehand/slave/hand_command"]}
    q = {tuple(s["q"]) for s in recorded["telehand/slave/hand_state"]}
    assert q_des and q

    limits = urdf_limits()
    for js in got["joint_states"]:
        assert list(js.name) == HAND_NAMES
        # The value published as ah_joint{k} is the recorded q of URDF joint WONIK_TO_URDF[k].
        as_urdf = [0.0] * 16
        for k, v in enumerate(js.position):
            as_urdf[WONIK_TO_URDF[k]] = v
        assert tuple(as_urdf) in q, "a JointState that is no recorded hand state in Wonik's order"
    for c in got["commands"]:
        as_urdf = [0.0] * 16
        for k, v in enumerate(c.data):
            as_urdf[WONIK_TO_URDF[k]] = v
        assert tuple(as_urdf) in q_des, "a command array that is no recorded q_des in Wonik's order"
        # Wonik's ah_joint00 is the thumb's first joint, limited to 0.263..1.396 rad.
        lo, hi = limits["joint_12"]
        assert lo <= c.data[0] <= hi, (c.data[0], lo, hi)
        for k in range(16):
            lo, hi = limits[f"joint_{WONIK_TO_URDF[k]}"]
            assert lo - 1e-9 <= c.data[k] <= hi + 1e-9, (k, c.data[k])


@pytest.mark.parametrize("change, named", [
    ("drop", '"joint_13" is not mapped'),
    ("repeat", '"joint_12" is mapped twice'),
])
def test_a_joint_table_with_a_missing_or_repeated_joint_is_a_start_up_error(change, named):
    rows = [(u, f"ah_joint{k // 4}{k % 4}", k) for k, u in enumerate(f"joint_{i}" for i in WONIK_TO_URDF)]
    if change == "drop":
        rows = rows[:1] + rows[2:]
    else:
        rows[1] = ("joint_12", rows[1][1], rows[1][2])
    table = ",\n".join(f'  {{ urdf = "{u}", driver = "{d}", command_index = {k} }}' for u, d, k in rows)
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "mapping.toml"
        cfg.write_text(f"[bridge]\nenabled = true\nhand_joints = [\n{table}\n]\n")
        r = subprocess.run([str(teleopd_binary()), "--config", str(cfg), "run"], capture_output=True, text=True,
                           timeout=60)
    assert r.returncode == 2, r.stderr
    assert "mapping.toml" in r.stderr and "bridge.hand_joints" in r.stderr and named in r.stderr, r.stderr


def child_pid(parent: int, stage: str) -> int:
    """The pid of `teleopd <stage>` started by the supervisor `parent`."""
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmd = (entry / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid == parent and stage.encode() in cmd:
            return int(entry.name)
    raise LookupError(f"no {stage} stage under {parent}")


def decode_feedback_datagram(d: bytes) -> dict:
    """docs/haptics.md, written from the table: 68 bytes, little endian."""
    assert len(d) == 68, len(d)
    assert struct.unpack("<I", d[64:])[0] == zlib.crc32(d[:64]), "CRC-32"
    magic, version, flags, count, seq, stamp = struct.unpack("<4sBBHQQ", d[:24])
    assert (magic, version, count) == (b"THFB", 1, 5)
    return {"seq": seq, "stamp": stamp, "zeroed": flags & 1, "values": list(struct.unpack("<5d", d[24:64]))}


def test_haptic_feedback_crosses_the_link_and_reaches_udp_and_ros2():
    """The slave's contact forces come back as glove feedback: delayed by the
    link, zero for fingers without contact, zeroed within the hold time
    when the link stops, and received by a UDP listener and a Cyclone
    subscriber (a glove SDK and a glove haptics controller)."""
    from mcap.reader import make_reader
    import json

    domain = domain_for("feedback")
    listener = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    listener.bind(("127.0.0.1", 0))
    listener.settimeout(0.01)
    port = listener.getsockname()[1]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        # A link back with a fixed 30 ms delay and nothing lost: every feedback is at least that old.
        profile = (ROOT / "crates" / "link-emulator" / "profiles" / "5g.toml").read_text()
        profile = profile.replace("mean_ms = 20.0", "mean_ms = 30.0").replace("jitter_ms = 3.5355339", "jitter_ms = 0.0")
        profile = profile.replace("probability = 0.001", "probability = 0.0")
        (tmp / "fixed30.toml").write_text(profile)
        cfg = write_config(tmp, domain, stages='["master", "link", "slave", "record"]')
        text = cfg.read_text()
        text = text.replace('to_operator = "5g"', f'to_operator = "{tmp / "fixed30.toml"}"')
        text = text.replace('feedback_udp = ""', f'feedback_udp = "127.0.0.1:{port}"')
        cfg.write_text(text)
        dp = DomainParticipant(domain)
        reader = DataReader(dp, Topic(dp, "rt/glove_haptics_controller/commands", Float64MultiArray), qos=RELIABLE_QOS)
        daemon = Daemon(cfg)
        datagrams, ros = [], []
        stopped = None
        try:
            t0 = time.monotonic()
            while time.monotonic() - t0 < 40 and daemon.proc.poll() is None:
                try:
                    datagram = listener.recv(2048)
                    # The domains' RTPS ports lie in the ephemeral range, so the
                    # kernel may hand this listener a port a DDS participant (ours
                    # or an earlier test's, still in a peer's cache) is sent
                    # discovery on. Those are not the daemon's; anything else is
                    # decoded and must be feedback.
                    if not datagram.startswith(b"RTPS"):
                        datagrams.append(decode_feedback_datagram(datagram))
                except socket.timeout:
                    pass
                ros.extend(reader.take(N=100))
                fresh = [d for d in datagrams if not d["zeroed"]]
                if stopped is None and len(fresh) > 100 and len(ros) > 50:
                    # The link stops for 0.6 s (its heartbeat timeout is 1 s: not restarted).
                    link = child_pid(daemon.proc.pid, "link")
                    stopped = (time.monotonic_ns(), None)
                    os.kill(link, signal.SIGSTOP)
                    time.sleep(0.6)
                    resumed = time.monotonic_ns()
                    os.kill(link, signal.SIGCONT)
                    stopped = (stopped[0], resumed)
                    t_after = time.monotonic()
                if stopped is not None and time.monotonic() - t_after > 1.5:
                    break
        finally:
            log = daemon.stop()
        assert stopped is not None, f"not enough feedback arrived; teleopd said:\n{log[-3000:]}"
        topics: dict[str, list[dict]] = {}
        with open(tmp / "out" / "teleopd.mcap", "rb") as f:
            for _, channel, message in make_reader(f).iter_messages():
                topics.setdefault(channel.topic, []).append(json.loads(message.data))
    rendered = topics["telehand/master/feedback"]
    sent_states = {s["header"]["stamp_ns"]: s for s in topics["telehand/slave/hand_state"]}
    by_seq = {f["header"]["seq"]: f for f in rendered}

    # Every datagram is a recorded feedback message, bit for bit.
    assert len(datagrams) > 100
    seqs = sorted(by_seq)
    missing = [d["seq"] for d in datagrams if d["seq"] not in by_seq]
    assert not missing, (missing[:5], seqs[:5], seqs[-5:])
    for d in datagrams:
        f = by_seq[d["seq"]]
        assert (d["stamp"], d["zeroed"]) == (f["header"]["stamp_ns"], f["zeroed"])
        assert struct.pack("<5d", *d["values"]) == struct.pack("<5d", *f["values"])
    # The ROS 2 subscriber gets the same values.
    values = {tuple(f["values"]) for f in rendered}
    assert ros and all(len(m.data) == 5 and tuple(m.data) in values for m in ros)

    fresh = [f for f in rendered if not f["zeroed"]]
    # Contact: the Rust plant's tripod thumb presses hardest (index, middle
    # share the rest); the ring finger touches nothing, nor (through it) does
    # the little finger.
    assert all(f["values"][0] > 0 for f in fresh[-50:]), fresh[-1]
    assert all(f["values"][3] == 0 and f["values"][4] == 0 for f in rendered)
    # Delayed by the link: each fresh value is the value of a hand state the
    # slave sent at least the link's 30 ms before.
    for f in fresh:
        s = sent_states[f["state_stamp_ns"]]
        assert f["values"] == s["feedback"]
        assert f["header"]["stamp_ns"] - s["header"]["stamp_ns"] >= 30 * 1_000_000
    # The link stops: zero within the hold time (100 ms), for as long as it is stopped.
    stop_ns, resume_ns = stopped
    during = [f for f in rendered if stop_ns + 105 * 1_000_000 < f["header"]["stamp_ns"] < resume_ns]
    assert len(during) > 15 and all(f["zeroed"] == 1 and not any(f["values"]) for f in during)
    after = [f for f in rendered if f["header"]["stamp_ns"] > resume_ns + 300 * 1_000_000]
    assert after and not after[-1]["zeroed"], "feedback resumes with the link"


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
