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
import subprocess
import sys
import tempfile
import time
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
glove_input = true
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


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
