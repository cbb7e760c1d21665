"""The daemon's iceoryx2 services from Python, through the `iceoryx2`
package (a real peer of the Rust stages, no bindings in between).

The wire types are ctypes mirrors of the `#[repr(C)]` structs of
`crates/msgs`, with the same iceoryx2 type names (`telehand/<Type>`), so
Python opens the very services the Rust stages create; `check_layout`
compares their sizes with the Rust ones. `open_node` reads the same
iceoryx2 configuration as the stages (config/iceoryx2.toml with the run's
namespace in the prefix), and `service` opens a service with the buffering
of `crates/teleopd/src/transport.rs` (`spec_of`).
"""

from __future__ import annotations

import ctypes
import os
import tempfile
import time
from pathlib import Path
from typing import Any

import iceoryx2 as iox2  # type: ignore[import-untyped]

from . import _telehand

HAND_JOINTS = _telehand.HAND_JOINTS
_F64 = ctypes.c_double
_J = _F64 * HAND_JOINTS


class Header(ctypes.Structure):
    _fields_ = [("seq", ctypes.c_uint64), ("stamp_ns", ctypes.c_uint64)]


class PoseMsg(ctypes.Structure):
    _fields_ = [("position", _F64 * 3), ("orientation", _F64 * 4)]  # orientation x, y, z, w


class HandCommand(ctypes.Structure):
    _fields_ = [
        ("header", Header),
        ("intent_seq", ctypes.c_uint64),
        ("tau", _J),
        ("q_des", _J),
        ("qd_des", _J),
        ("mode", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name() -> str:
        return "telehand/HandCommand"


class HandState(ctypes.Structure):
    _fields_ = [
        ("header", Header),
        ("intent_seq", ctypes.c_uint64),
        ("q", _J),
        ("qd", _J),
        ("tau", _J),
        ("object", PoseMsg),
        ("object_rotation", _F64 * 3),
        ("intent_stamp_ns", ctypes.c_uint64),
        ("intent_held_ns", ctypes.c_uint64),
        ("response_lag_ns", ctypes.c_uint64),
        ("goal_lookahead_ns", ctypes.c_uint64),
        ("contact_normal_n", _F64 * 4),  # index, middle, ring, thumb (N, pressing >= 0)
        ("feedback", _F64 * 5),  # glove thumb, index, middle, ring, little (0..1, the slave's)
    ]

    @staticmethod
    def type_name() -> str:
        return "telehand/HandState"


class Heartbeat(ctypes.Structure):
    _fields_ = [("header", Header), ("stage", ctypes.c_uint32), ("pid", ctypes.c_uint32)]

    @staticmethod
    def type_name() -> str:
        return "telehand/Heartbeat"


class StageStats(ctypes.Structure):
    _fields_ = [
        ("header", Header),
        ("iterations", ctypes.c_uint64),
        ("deadline_misses", ctypes.c_uint64),
        ("rejected", ctypes.c_uint64),
        ("mean_step_ns", _F64),
        ("max_step_ns", _F64),
        ("latency_p50_ms", _F64),
        ("latency_p99_ms", _F64),
        ("error_rms_rad", _F64),
        ("tracking_rms_rad", _F64),
        ("lookahead", ctypes.c_uint32),
        ("stage", ctypes.c_uint32),
        ("input_malformed", ctypes.c_uint64),
        ("input_stale", ctypes.c_uint64),
        ("input_out_of_order", ctypes.c_uint64),
        ("start_blocked_rad", _F64),
        ("start_blocked_joint", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
        ("feedback_rendered", ctypes.c_uint64),
        ("feedback_zeroed", ctypes.c_uint64),
        ("feedback_peak", _F64),
        ("response_lag_ms", _F64),
        ("goal_lookahead_ms", _F64),
    ]

    @staticmethod
    def type_name() -> str:
        return "telehand/StageStats"


class HapticFeedback(ctypes.Structure):
    _fields_ = [
        ("header", Header),
        ("state_stamp_ns", ctypes.c_uint64),
        ("age_ns", ctypes.c_uint64),
        ("values", _F64 * 5),  # glove thumb, index, middle, ring, little
        ("zeroed", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name() -> str:
        return "telehand/HapticFeedback"


#: StageId of the plant process (crates/msgs `StageId::Plant`).
STAGE_PLANT = 5

#: Per-service buffering, as `spec_of` in crates/teleopd/src/transport.rs.
_CONTROL = {"buffer": 64, "safe_overflow": True, "max_publishers": 2, "max_subscribers": 4}
_SPECS = {
    "telehand/heartbeat": {"buffer": 256, "safe_overflow": True, "max_publishers": 8, "max_subscribers": 4},
    "telehand/stats": {"buffer": 256, "safe_overflow": True, "max_publishers": 8, "max_subscribers": 4},
    "telehand/slave/hand_command": {**_CONTROL, "buffer": 128},
}


def layout_of(t: type[ctypes.Structure]) -> list[tuple[str, int, int]]:
    """A mirror's `(field, offset, size)` in memory order, as
    `_telehand.message_layouts()` gives the Rust type's."""
    names = [f[0] for f in t._fields_]
    return [(name, getattr(t, name).offset, getattr(t, name).size) for name in names]


def check_layout() -> None:
    """Raises TypeError if a mirror's size, type name or any field's name,
    offset or size differs from the Rust type's."""
    sizes, names = _telehand.message_sizes(), _telehand.message_type_names()
    layouts = _telehand.message_layouts()
    for t in (HandCommand, HandState, Heartbeat, StageStats, HapticFeedback):
        if ctypes.sizeof(t) != sizes[t.__name__] or t.type_name() != names[t.__name__]:
            raise TypeError(
                f"{t.__name__}: Python {ctypes.sizeof(t)} bytes {t.type_name()!r}, "
                f"Rust {sizes[t.__name__]} bytes {names[t.__name__]!r}"
            )
        rust = [tuple(f) for f in layouts[t.__name__]]
        if layout_of(t) != rust:
            raise TypeError(f"{t.__name__}: Python fields {layout_of(t)}, Rust {rust}")
    for part in (Header, PoseMsg):
        if layout_of(part) != [tuple(f) for f in layouts[part.__name__]]:
            raise TypeError(f"{part.__name__}: Python fields {layout_of(part)}, Rust {layouts[part.__name__]}")


def open_node(namespace: str, name: str) -> Any:
    """An iceoryx2 node with the daemon's configuration and namespace."""
    text = (Path(_telehand.__file__).resolve().parents[2] / "config" / "iceoryx2.toml").read_text()
    text = text.replace('prefix = "telehand_"', f'prefix = "telehand_{namespace}"')
    fd, path = tempfile.mkstemp(prefix="telehand-iceoryx2-", suffix=".toml")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        config = iox2.config.from_file(iox2.FilePath.new(path))
    finally:
        os.unlink(path)
    return (
        iox2.NodeBuilder.new()
        .name(iox2.NodeName.new(name))
        .config(config)
        .signal_handling_mode(iox2.SignalHandlingMode.Disabled)
        .create(iox2.ServiceType.Ipc)
    )


def service(node: Any, name: str, payload: type) -> Any:
    """Opens (or creates) service `name` with its payload type and buffering."""
    spec = _SPECS.get(name, _CONTROL)
    return (
        node.service_builder(iox2.ServiceName.new(name))
        .publish_subscribe(payload)
        .subscriber_max_buffer_size(spec["buffer"])
        .enable_safe_overflow(spec["safe_overflow"])
        .max_publishers(spec["max_publishers"])
        .max_subscribers(spec["max_subscribers"])
        .history_size(0)
        .open_or_create()
    )


def subscriber(svc: Any, name: str) -> Any:
    return svc.subscriber_builder().buffer_size(_SPECS.get(name, _CONTROL)["buffer"]).create()


def handshake(svc: Any, publisher: Any, subscribers: int, timeout: float, what: str) -> None:
    """Waits until `subscribers` are on the service, then connects (as the
    Rust stages do: samples sent before would be lost)."""
    end = time.monotonic() + timeout
    while svc.dynamic_config.number_of_subscribers < subscribers:
        if time.monotonic() > end:
            have = svc.dynamic_config.number_of_subscribers
            raise TimeoutError(f"{what}: {have} of {subscribers} subscribers after {timeout:.1f} s")
        time.sleep(0.005)
    publisher.update_connections()


def drain(sub: Any) -> list[Any]:
    """Every queued sample's payload (copied), oldest first."""
    out: list[Any] = []
    while True:
        sample = sub.receive()
        if sample is None:
            return out
        p = sample.payload().contents
        copy = type(p)()
        ctypes.pointer(copy)[0] = p
        out.append(copy)
        sample.delete()
