//! Conversions between telehand's wire types and the ROS 2 messages. Pure
//! functions: the clock mapping comes in as an argument.

use telehand_msgs::{
    GLOVE_ENCODERS, GloveSample, HAND_JOINTS, HandCommand, HandState, HapticFeedback, Header, PoseMsg, StageId,
    StageStats,
};

use super::dds::RosClock;
use super::joint_map::JointMap;
use super::ros_msgs::{
    DiagnosticArray, DiagnosticStatus, Float64MultiArray, JointState, KeyValue, Point, Pose, PoseStamped, Quaternion,
    RosHeader, Time,
};

/// Frame of the hand's poses: the Allegro URDF's root link.
pub const HAND_FRAME: &str = "base_link";

fn header(stamp_mono_ns: u64, clock: &RosClock, frame: &str) -> RosHeader {
    RosHeader { stamp: Time::from_ns(clock.to_ros(stamp_mono_ns)), frame_id: frame.to_string() }
}

/// Hand state → `sensor_msgs/JointState`: the driver's names and order
/// (`map`), not telehand's URDF order.
pub fn joint_state(s: &HandState, map: &JointMap, clock: &RosClock) -> JointState {
    JointState {
        header: header(s.header.stamp_ns, clock, ""),
        name: map.driver_names().to_vec(),
        position: map.to_driver(&s.q).to_vec(),
        velocity: map.to_driver(&s.qd).to_vec(),
        effort: map.to_driver(&s.tau).to_vec(),
    }
}

/// Pose → `geometry_msgs/PoseStamped`.
pub fn pose_stamped(p: &PoseMsg, stamp_mono_ns: u64, clock: &RosClock, frame: &str) -> PoseStamped {
    PoseStamped { header: header(stamp_mono_ns, clock, frame), pose: pose(p) }
}

/// telehand pose → `geometry_msgs/Pose`.
pub fn pose(p: &PoseMsg) -> Pose {
    let [x, y, z] = p.position;
    let [qx, qy, qz, qw] = p.orientation;
    Pose { position: Point { x, y, z }, orientation: Quaternion { x: qx, y: qy, z: qz, w: qw } }
}

/// `geometry_msgs/Pose` → telehand pose, `None` unless finite with a
/// quaternion of non-zero norm (normalised).
pub fn pose_from_ros(p: &Pose) -> Option<PoseMsg> {
    let o = p.orientation;
    let n = (o.x * o.x + o.y * o.y + o.z * o.z + o.w * o.w).sqrt();
    if !(n.is_finite() && n > 1e-9) {
        return None;
    }
    let m = PoseMsg {
        position: [p.position.x, p.position.y, p.position.z],
        orientation: [o.x / n, o.y / n, o.z / n, o.w / n],
    };
    m.is_finite().then_some(m)
}

/// Command → `std_msgs/Float64MultiArray` of the 16 desired joint
/// positions in the driver's command order (`map`), the form a ros2_control
/// ForwardCommandController (Wonik's `allegro_hand_position_controller`) takes.
pub fn position_command(c: &HandCommand, map: &JointMap) -> Float64MultiArray {
    Float64MultiArray { data: map.to_driver(&c.q_des).to_vec(), ..Float64MultiArray::default() }
}

/// Haptic feedback → `std_msgs/Float64MultiArray` of the five glove
/// values (thumb, index, middle, ring, little; 0..1), empty layout.
pub fn feedback(f: &HapticFeedback) -> Float64MultiArray {
    Float64MultiArray { data: f.values.to_vec(), ..Float64MultiArray::default() }
}

/// Stage statistics → one `diagnostic_msgs/DiagnosticStatus`, `stale` when
/// the stage has not reported recently.
pub fn diagnostic_status(s: &StageStats, stale: bool) -> DiagnosticStatus {
    let stage = match StageId::from_u32(s.stage) {
        Some(StageId::Master) => "master",
        Some(StageId::Link) => "link",
        Some(StageId::Slave) => "slave",
        Some(StageId::Record) => "record",
        Some(StageId::Bridge) => "bridge",
        Some(StageId::Plant) => "plant",
        None => "unknown",
    };
    let waiting = s.start_blocked_joint.checked_sub(1).map(|j| {
        let name = crate::config::hand_urdf_joint_names()
            .ok()
            .and_then(|n| n.get(j as usize).cloned())
            .unwrap_or_else(|| format!("joint {j}"));
        format!("safe start: waiting, the hand's {name} is {:.3} rad from the start pose", s.start_blocked_rad)
    });
    let level = if stale {
        DiagnosticStatus::STALE
    } else if waiting.is_some() || s.deadline_misses * 100 > s.iterations.max(1) {
        DiagnosticStatus::WARN
    } else {
        DiagnosticStatus::OK
    };
    let message = match (level, waiting) {
        (DiagnosticStatus::STALE, _) => "no statistics recently".to_string(),
        (_, Some(why)) => why,
        (DiagnosticStatus::WARN, None) => "more than 1 % of loop deadlines missed".to_string(),
        _ => "running".to_string(),
    };
    let kv = |key: &str, value: String| KeyValue { key: key.into(), value };
    DiagnosticStatus {
        level,
        name: format!("telehand: {stage}"),
        message,
        hardware_id: "telehand".into(),
        values: vec![
            kv("iterations", s.iterations.to_string()),
            kv("deadline_misses", s.deadline_misses.to_string()),
            kv("rejected", s.rejected.to_string()),
            kv("mean_step_us", format!("{:.3}", s.mean_step_ns * 1e-3)),
            kv("max_step_us", format!("{:.3}", s.max_step_ns * 1e-3)),
            kv("latency_p50_ms", format!("{:.3}", s.latency_p50_ms)),
            kv("latency_p99_ms", format!("{:.3}", s.latency_p99_ms)),
            kv("error_rms_rad", format!("{:.6}", s.error_rms_rad)),
            kv("tracking_rms_rad", format!("{:.6}", s.tracking_rms_rad)),
            kv("lookahead", s.lookahead.to_string()),
            kv("input_malformed", s.input_malformed.to_string()),
            kv("input_stale", s.input_stale.to_string()),
            kv("input_out_of_order", s.input_out_of_order.to_string()),
            kv("feedback_rendered", s.feedback_rendered.to_string()),
            kv("feedback_zeroed", s.feedback_zeroed.to_string()),
        ],
    }
}

/// Every stage's latest statistics → `diagnostic_msgs/DiagnosticArray`.
pub fn diagnostics<'a>(
    latest: impl IntoIterator<Item = (&'a StageStats, bool)>,
    now_mono_ns: u64,
    clock: &RosClock,
) -> DiagnosticArray {
    DiagnosticArray {
        header: header(now_mono_ns, clock, ""),
        status: latest.into_iter().map(|(s, stale)| diagnostic_status(s, stale)).collect(),
    }
}

/// Why a JointState was not taken.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum JointStateError {
    /// A joint the mapping needs is missing.
    #[error("joint {0:?} is missing")]
    Missing(String),
    /// Fewer positions than joints.
    #[error("{got} positions for {want} joints")]
    Length {
        /// Positions in the message.
        got: usize,
        /// Joints wanted.
        want: usize,
    },
}

/// `out[i]` = the value of joint `names[i]` in `js` (by name), or by
/// position when `js` carries no names; missing velocities/efforts are 0.
fn pick<const N: usize>(
    js: &JointState,
    names: &[String],
    values: &[f64],
    required: bool,
) -> Result<[f64; N], JointStateError> {
    let mut out = [0.0; N];
    if values.is_empty() && !required {
        return Ok(out);
    }
    if js.name.is_empty() {
        if values.len() < N {
            return Err(JointStateError::Length { got: values.len(), want: N });
        }
        out.copy_from_slice(&values[..N]);
        return Ok(out);
    }
    for (o, want) in out.iter_mut().zip(names) {
        let k = js.name.iter().position(|n| n == want).ok_or_else(|| JointStateError::Missing(want.clone()))?;
        *o = *values.get(k).ok_or(JointStateError::Length { got: values.len(), want: js.name.len() })?;
    }
    Ok(out)
}

/// A glove's `sensor_msgs/JointState` → a glove sample stamped on the
/// monotonic clock (by `clock`), with sequence number `seq`.
pub fn glove_sample(
    js: &JointState,
    names: &[String],
    seq: u64,
    clock: &RosClock,
) -> Result<GloveSample, JointStateError> {
    let encoders = pick::<GLOVE_ENCODERS>(js, names, &js.position, true)?;
    Ok(GloveSample {
        header: Header { seq, stamp_ns: clock.to_mono(js.header.stamp.to_ns()) },
        encoders,
        ..GloveSample::default()
    })
}

/// A real hand's `sensor_msgs/JointState` as (q, qd, tau) in telehand's
/// URDF order, read by [`JointMap::read_joint_state`].
pub type HandJoints = ([f64; HAND_JOINTS], [f64; HAND_JOINTS], [f64; HAND_JOINTS]);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bridge::config::BridgeConfig;

    #[test]
    fn time_and_clock_round_trip() {
        let c = RosClock::with_offset(1_700_000_000_000_000_000);
        let t = Time::from_ns(c.to_ros(123_456_789_012));
        assert_eq!(c.to_mono(t.to_ns()), 123_456_789_012);
        assert_eq!(t.nanosec, 456_789_012);
    }

    #[test]
    fn joint_states_and_commands_leave_in_the_drivers_order_and_come_back() {
        let map = BridgeConfig::default().hand_joint_map().unwrap();
        let mut s = HandState::default();
        let mut c = HandCommand::default();
        for i in 0..HAND_JOINTS {
            s.q[i] = i as f64 * 0.1;
            s.qd[i] = -(i as f64);
            c.q_des[i] = 100.0 + i as f64;
        }
        let clock = RosClock::with_offset(0);
        let mut js = joint_state(&s, &map, &clock);
        // Wonik V4: ah_joint00..03 are the thumb, telehand's joint_12..15.
        assert_eq!((js.name[0].as_str(), js.position[0], js.velocity[3]), ("ah_joint00", s.q[12], -15.0));
        assert_eq!((js.name[4].as_str(), js.position[4]), ("ah_joint10", 0.0));
        assert_eq!(&position_command(&c, &map).data[..4], &[112.0, 113.0, 114.0, 115.0]);
        // Reversed order: read by name.
        js.name.reverse();
        js.position.reverse();
        js.velocity.reverse();
        js.effort.reverse();
        let (q, qd, _) = map.read_joint_state(&js).unwrap();
        assert_eq!(q, s.q);
        assert_eq!(qd, s.qd);
        js.name[0] = "other".into();
        assert!(matches!(map.read_joint_state(&js), Err(JointStateError::Missing(_))));
    }

    #[test]
    fn glove_without_names_is_read_by_position() {
        let names = BridgeConfig::default().glove_joint_names;
        let js = JointState {
            header: RosHeader { stamp: Time { sec: 2, nanosec: 5 }, frame_id: String::new() },
            position: (0..11).map(|i| i as f64).collect(),
            ..JointState::default()
        };
        let g = glove_sample(&js, &names, 3, &RosClock::with_offset(1_000_000_000)).unwrap();
        assert_eq!(g.header.stamp_ns, 1_000_000_005);
        assert_eq!(g.encoders[10], 10.0);
        let short = JointState { position: vec![0.0; 5], ..js };
        assert!(glove_sample(&short, &names, 0, &RosClock::with_offset(0)).is_err());
    }

    #[test]
    fn a_waiting_safe_start_is_a_warning_naming_the_joint() {
        let s = StageStats {
            stage: StageId::Slave as u32,
            start_blocked_joint: 14,
            start_blocked_rad: 0.95,
            ..StageStats::default()
        };
        let d = diagnostic_status(&s, false);
        assert_eq!(d.level, DiagnosticStatus::WARN);
        assert!(d.message.contains("joint_13") && d.message.contains("0.950"), "{}", d.message);
        assert_eq!(diagnostic_status(&StageStats::default(), false).level, DiagnosticStatus::OK);
    }

    #[test]
    fn bad_poses_are_refused() {
        let mut p = pose(&PoseMsg::default());
        assert!(pose_from_ros(&p).is_some());
        p.orientation = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
        assert!(pose_from_ros(&p).is_none());
        p.orientation.w = 2.0;
        assert_eq!(pose_from_ros(&p).unwrap().orientation[3], 1.0);
        p.position.x = f64::NAN;
        assert!(pose_from_ros(&p).is_none());
    }
}
