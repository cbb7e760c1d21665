//! The message types.

use bytemuck::{Pod, Zeroable};
#[cfg(feature = "iceoryx2")]
use iceoryx2::prelude::ZeroCopySend;

use crate::wire::Wire;
use crate::{FEEDBACK_FINGERS, GLOVE_ENCODERS, HAND_JOINTS};

/// Opens every message.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable, serde::Serialize, serde::Deserialize)]
#[repr(C)]
#[cfg_attr(feature = "iceoryx2", derive(ZeroCopySend), type_name("telehand/Header"))]
pub struct Header {
    /// Sequence number, counting up from 0 per publisher.
    pub seq: u64,
    /// Monotonic time (ns) of the sample this message derives from.
    pub stamp_ns: u64,
}

/// A rigid pose: position (m) and orientation as a unit quaternion
/// `(x, y, z, w)`, as in ROS `geometry_msgs/Pose`.
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, serde::Serialize, serde::Deserialize)]
#[repr(C)]
#[cfg_attr(feature = "iceoryx2", derive(ZeroCopySend), type_name("telehand/PoseMsg"))]
pub struct PoseMsg {
    /// Position (m).
    pub position: [f64; 3],
    /// Orientation `(x, y, z, w)`.
    pub orientation: [f64; 4],
}

impl Default for PoseMsg {
    fn default() -> Self {
        Self { position: [0.0; 3], orientation: [0.0, 0.0, 0.0, 1.0] }
    }
}

impl PoseMsg {
    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.position.iter().chain(self.orientation.iter()).all(|x| x.is_finite())
    }
}

macro_rules! zeroed_default {
    ($($t:ty),*) => {$(
        impl Default for $t {
            fn default() -> Self {
                Zeroable::zeroed()
            }
        }
    )*};
}

/// Why a message was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum SampleError {
    /// A NaN or infinite value.
    #[error("field '{0}' is not finite")]
    NonFinite(&'static str),
    /// A value outside its range.
    #[error("field '{0}' is out of range")]
    OutOfRange(&'static str),
}

/// One reading of the glove's 11 encoders (rad), in the glove URDF's joint
/// order (see `urdf/dexmo_glove_left.urdf`).
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, serde::Serialize, serde::Deserialize)]
#[repr(C)]
#[cfg_attr(feature = "iceoryx2", derive(ZeroCopySend), type_name("telehand/GloveSample"))]
pub struct GloveSample {
    /// Sequence and sample time.
    pub header: Header,
    /// Encoder angles (rad).
    pub encoders: [f64; GLOVE_ENCODERS],
    /// Ground truth of a synthetic operator: the held object's rotation
    /// vector (rad) in the operator's frame; zero for a real glove.
    pub truth_rotation: [f64; 3],
    /// 1 when `truth_rotation` is meaningful.
    pub has_truth: u32,
    /// Which task (episode) of the operator produced the sample.
    pub task: u32,
}

impl GloveSample {
    /// Rejects NaN/Inf encoder values.
    pub fn validate(&self) -> Result<(), SampleError> {
        if !self.encoders.iter().all(|x| x.is_finite()) {
            return Err(SampleError::NonFinite("encoders"));
        }
        if !self.truth_rotation.iter().all(|x| x.is_finite()) {
            return Err(SampleError::NonFinite("truth_rotation"));
        }
        Ok(())
    }
}

/// The operator's intent: the goal pose of the held object, as estimated
/// from the glove and as predicted ahead.
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, serde::Serialize, serde::Deserialize)]
#[repr(C)]
#[cfg_attr(feature = "iceoryx2", derive(ZeroCopySend), type_name("telehand/Intent"))]
pub struct Intent {
    /// Sequence and the time of the glove sample it derives from.
    pub header: Header,
    /// Sequence number of that glove sample.
    pub glove_seq: u64,
    /// Lookahead of the prediction (ns); 0 when not predicted.
    pub lookahead_ns: u64,
    /// Estimated goal pose `T_o` at the sample time.
    pub estimated: PoseMsg,
    /// Predicted goal pose `m` samples ahead.
    pub predicted: PoseMsg,
    /// Estimated rotation angles θ (rad) about x, y, z.
    pub theta: [f64; 3],
    /// Predicted angles θ(t + m).
    pub theta_predicted: [f64; 3],
    /// Lookahead in samples, m.
    pub lookahead_steps: u32,
    /// 1 when `predicted` differs from `estimated` (a predictor ran).
    pub is_predicted: u32,
    /// The goal's angular velocity ω at the sample (rad/s, hand frame):
    /// teleopd sends the slope at the sample of a least-squares fit to θ
    /// over its last `master.rate_window_ms` (`master.rate_fit`; a window
    /// that grows with the noise up to `master.rate_window_max_ms`), not
    /// the noisy per-sample rate.
    pub omega: [f64; 3],
    /// The predicted trajectory: `horizon[k - 1]` = θ̂(t + k · period) for
    /// k = 1 ..= `horizon_len` (rad); the rest is zero. The slave picks the
    /// sample that matches this message's own delay.
    #[serde(with = "serde_big_array::BigArray")]
    pub horizon: [[f64; 3]; crate::INTENT_HORIZON],
    /// The horizon's time step (ns): the glove's sample period.
    pub horizon_period_ns: u64,
    /// Valid samples in `horizon` (0: none, no predictor ran).
    pub horizon_len: u32,
    /// Zero (keeps the struct free of padding).
    pub reserved: u32,
}

impl Intent {
    /// Rejects NaN/Inf poses.
    pub fn validate(&self) -> Result<(), SampleError> {
        if !self.estimated.is_finite() {
            return Err(SampleError::NonFinite("estimated"));
        }
        if !self.predicted.is_finite() {
            return Err(SampleError::NonFinite("predicted"));
        }
        if !self.omega.iter().chain(self.horizon.iter().flatten()).all(|x| x.is_finite()) {
            return Err(SampleError::NonFinite("horizon"));
        }
        if self.horizon_len as usize > crate::INTENT_HORIZON || (self.horizon_len > 0 && self.horizon_period_ns == 0) {
            return Err(SampleError::OutOfRange("horizon_len"));
        }
        Ok(())
    }
}

/// What the controller asks of the hand.
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, serde::Serialize, serde::Deserialize)]
#[repr(C)]
#[cfg_attr(feature = "iceoryx2", derive(ZeroCopySend), type_name("telehand/HandCommand"))]
pub struct HandCommand {
    /// Sequence and the time of the intent it serves.
    pub header: Header,
    /// Sequence number of the intent applied.
    pub intent_seq: u64,
    /// Joint torques (N·m), already clamped to the limits.
    pub tau: [f64; HAND_JOINTS],
    /// Desired joint positions (rad).
    pub q_des: [f64; HAND_JOINTS],
    /// Desired joint velocities (rad/s).
    pub qd_des: [f64; HAND_JOINTS],
    /// [`HandMode`] as a number.
    pub mode: u32,
    /// Padding, always 0.
    pub reserved: u32,
}

/// What the controller is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum HandMode {
    /// Following fresh intent.
    Track = 0,
    /// Intent is stale: holding pose, grip eased to the safe level.
    Hold = 1,
    /// Not yet started.
    Idle = 2,
}

impl HandMode {
    /// From the wire number.
    pub fn from_u32(v: u32) -> Option<Self> {
        match v {
            0 => Some(Self::Track),
            1 => Some(Self::Hold),
            2 => Some(Self::Idle),
            _ => None,
        }
    }
}

/// The hand's measured state and the held object's pose.
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, serde::Serialize, serde::Deserialize)]
#[repr(C)]
#[cfg_attr(feature = "iceoryx2", derive(ZeroCopySend), type_name("telehand/HandState"))]
pub struct HandState {
    /// Sequence and measurement time.
    pub header: Header,
    /// Sequence number of the last intent applied.
    pub intent_seq: u64,
    /// Joint positions (rad).
    pub q: [f64; HAND_JOINTS],
    /// Joint velocities (rad/s).
    pub qd: [f64; HAND_JOINTS],
    /// Joint torques applied (N·m).
    pub tau: [f64; HAND_JOINTS],
    /// The held object's pose `T` (the paper's camera measurement).
    pub object: PoseMsg,
    /// The object's rotation since the reference grasp, as a rotation
    /// vector (rad) in the palm frame: the quantity an intent commands.
    pub object_rotation: [f64; 3],
    /// Glove-sample time (`header.stamp_ns`) of the intent last applied; the
    /// master derives the round trip from it.
    pub intent_stamp_ns: u64,
    /// How long the slave had held that intent when this state left (ns,
    /// on the slave's own clock): the master subtracts it from the round
    /// trip, which leaves the link's share whichever clocks the hosts keep.
    pub intent_held_ns: u64,
    /// The robot's own response lag as the slave measures it online (ns):
    /// how far its object trails the goal it is given.
    pub response_lag_ns: u64,
    /// How far ahead of the applied intent's glove sample the slave's goal
    /// was taken from the predicted trajectory (ns): that intent's delay
    /// plus the response lag, capped by the horizon.
    pub goal_lookahead_ns: u64,
    /// Normal force (N) at each fingertip contact, the Allegro's fingers in
    /// URDF order (index, middle, ring, thumb): pressing only (≥ 0), 0
    /// without contact. The plant's figure (the Rust plant's contact model,
    /// MuJoCo's contacts, a real hand's sensors).
    pub contact_normal_n: [f64; 4],
    /// Haptic feedback for the operator's glove, one value per glove finger
    /// in [`FEEDBACK_FINGERS`] order, 0 (nothing) ..= 1 (full): the
    /// slave's mapping of `contact_normal_n` (docs/haptics.md).
    pub feedback: [f64; FEEDBACK_FINGERS],
}

impl HandState {
    /// Rejects NaN/Inf values.
    pub fn validate(&self) -> Result<(), SampleError> {
        if !self.q.iter().chain(self.qd.iter()).chain(self.tau.iter()).all(|x| x.is_finite()) {
            return Err(SampleError::NonFinite("joint state"));
        }
        if !self.object.is_finite() {
            return Err(SampleError::NonFinite("object"));
        }
        if !self.contact_normal_n.iter().all(|x| x.is_finite()) {
            return Err(SampleError::NonFinite("contact_normal_n"));
        }
        if !self.feedback.iter().all(|x| x.is_finite()) {
            return Err(SampleError::NonFinite("feedback"));
        }
        if !self.feedback.iter().all(|x| (0.0..=1.0).contains(x)) {
            return Err(SampleError::OutOfRange("feedback"));
        }
        Ok(())
    }
}

/// Which stage a heartbeat or statistic comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum StageId {
    /// Glove source, estimator, predictor.
    Master = 0,
    /// Channel model.
    Link = 1,
    /// Controller and plant.
    Slave = 2,
    /// MCAP recorder.
    Record = 3,
    /// ROS 2 bridge.
    Bridge = 4,
    /// External plant (the MuJoCo hand of `python -m telehand.sim.plant`).
    Plant = 5,
}

impl StageId {
    /// From the wire number.
    pub fn from_u32(v: u32) -> Option<Self> {
        match v {
            0 => Some(Self::Master),
            1 => Some(Self::Link),
            2 => Some(Self::Slave),
            3 => Some(Self::Record),
            4 => Some(Self::Bridge),
            5 => Some(Self::Plant),
            _ => None,
        }
    }
}

/// A stage's sign of life.
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, serde::Serialize, serde::Deserialize)]
#[repr(C)]
#[cfg_attr(feature = "iceoryx2", derive(ZeroCopySend), type_name("telehand/Heartbeat"))]
pub struct Heartbeat {
    /// Sequence and send time.
    pub header: Header,
    /// [`StageId`] as a number.
    pub stage: u32,
    /// The stage's process id.
    pub pid: u32,
}

/// A figure that may be NaN (no samples yet) from JSON, where NaN is
/// written as `null` (the recorder's MCAP encoding): `null` reads back as NaN.
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    use serde::Deserialize as _;
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A stage's loop statistics since it started, and its live figures over
/// a recent window (about the last thousand samples; NaN while empty).
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, serde::Serialize, serde::Deserialize)]
#[repr(C)]
#[cfg_attr(feature = "iceoryx2", derive(ZeroCopySend), type_name("telehand/StageStats"))]
pub struct StageStats {
    /// Sequence and send time.
    pub header: Header,
    /// Loop iterations.
    pub iterations: u64,
    /// Iterations that started after their deadline.
    pub deadline_misses: u64,
    /// Input samples rejected (NaN, out of range, stale, time going back,
    /// corrupted on the link).
    pub rejected: u64,
    /// Mean time spent in one iteration (ns).
    #[serde(deserialize_with = "nan_if_null")]
    pub mean_step_ns: f64,
    /// Longest iteration (ns).
    #[serde(deserialize_with = "nan_if_null")]
    pub max_step_ns: f64,
    /// Median latency (ms): master, glove sample to hand state back (round
    /// trip); link, one-way delay of intents; slave, glove sample to intent
    /// applied.
    #[serde(deserialize_with = "nan_if_null")]
    pub latency_p50_ms: f64,
    /// 99th percentile of the same latency (ms).
    #[serde(deserialize_with = "nan_if_null")]
    pub latency_p99_ms: f64,
    /// RMS error (rad): master, prediction error |θ̂(t+m) − θ(t+m)|; slave,
    /// object-to-goal angle.
    #[serde(deserialize_with = "nan_if_null")]
    pub error_rms_rad: f64,
    /// Master only: RMS angle between the robot's object and the operator's
    /// intent at the same instant (rad).
    #[serde(deserialize_with = "nan_if_null")]
    pub tracking_rms_rad: f64,
    /// Master only: the lookahead in use (samples).
    pub lookahead: u32,
    /// [`StageId`] as a number.
    pub stage: u32,
    /// Inputs from outside dropped because they could not be read (the
    /// master's UDP glove: wrong length, magic, version, checksum, count,
    /// non-finite encoders).
    pub input_malformed: u64,
    /// Inputs from outside dropped because they arrived too late (the UDP
    /// glove: older than `master.glove_max_age_ms` on arrival).
    pub input_stale: u64,
    /// Inputs from outside dropped because they were not newer than the
    /// last one taken (the UDP glove: duplicated, replayed or reordered).
    pub input_out_of_order: u64,
    /// Slave only: how far (rad) the measured joint `start_blocked_joint`
    /// is from the controller's start pose while the safe start refuses to
    /// command the hand; 0 otherwise.
    #[serde(deserialize_with = "nan_if_null")]
    pub start_blocked_rad: f64,
    /// Slave only: 1 + the URDF index of the joint that keeps the safe
    /// start from commanding the hand; 0 when it is not waiting.
    pub start_blocked_joint: u32,
    /// Padding, 0.
    pub reserved: u32,
    /// Master only: haptic feedback messages rendered (UDP, ROS 2, recorder).
    pub feedback_rendered: u64,
    /// Master only: of those, zeroed because the hand state they would
    /// come from was older than `master.feedback_hold_ms`.
    pub feedback_zeroed: u64,
    /// Master only: the largest feedback value rendered so far.
    #[serde(deserialize_with = "nan_if_null")]
    pub feedback_peak: f64,
    /// The robot's response lag (ms): the slave's online measurement (on
    /// the master, as the hand states reported it; NaN until they did).
    #[serde(deserialize_with = "nan_if_null")]
    pub response_lag_ms: f64,
    /// Slave only: how far ahead of its intent's glove sample the goal was
    /// taken from the predicted trajectory (ms).
    #[serde(deserialize_with = "nan_if_null")]
    pub goal_lookahead_ms: f64,
}

/// Haptic feedback as the master renders it for the operator's glove
/// (`telehand/master/feedback`): the values of the newest hand state, or
/// zeros once that is older than the hold time.
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable, serde::Serialize, serde::Deserialize)]
#[repr(C)]
#[cfg_attr(feature = "iceoryx2", derive(ZeroCopySend), type_name("telehand/HapticFeedback"))]
pub struct HapticFeedback {
    /// Sequence number; the render time on the master's clock.
    pub header: Header,
    /// Stamp (slave clock) of the hand state the values come from; 0 before the first.
    pub state_stamp_ns: u64,
    /// That hand state's age at the render (ns): the time since it would
    /// have arrived by the fastest transit seen (the slave's clock is not
    /// the master's).
    pub age_ns: u64,
    /// Per glove finger in [`FEEDBACK_FINGERS`] order, 0 ..= 1.
    pub values: [f64; FEEDBACK_FINGERS],
    /// 1 when the values were zeroed (no hand state within the hold time).
    pub zeroed: u32,
    /// Padding, 0.
    pub reserved: u32,
}

zeroed_default!(GloveSample, Intent, HandCommand, HandState, Heartbeat, StageStats, HapticFeedback);

// The same names are the iceoryx2 type names (`#[type_name]` above), so
// peers in other languages (the Python plant) can open the services.
macro_rules! wire {
    ($($t:ident),*) => {$(
        impl Wire for $t {
            const NAME: &'static str = concat!("telehand/", stringify!($t));
        }
    )*};
}

wire!(Header, PoseMsg, GloveSample, Intent, HandCommand, HandState, Heartbeat, StageStats, HapticFeedback);

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(feature = "iceoryx2")]
    #[test]
    fn iceoryx2_type_names_are_the_wire_names() {
        fn check<T: Wire + ZeroCopySend>() {
            // SAFETY: `type_name` only returns the derive's string.
            assert_eq!(unsafe { <T as ZeroCopySend>::type_name() }, T::NAME);
        }
        check::<Header>();
        check::<PoseMsg>();
        check::<GloveSample>();
        check::<Intent>();
        check::<HandCommand>();
        check::<HandState>();
        check::<Heartbeat>();
        check::<StageStats>();
        check::<HapticFeedback>();
    }

    #[test]
    fn round_trip_through_bytes() {
        let mut s = HandState::default();
        s.header.seq = 42;
        s.q[3] = 0.5;
        s.object.orientation = [0.0, 0.0, 0.0, 1.0];
        let b = s.to_bytes().to_vec();
        assert_eq!(b.len(), std::mem::size_of::<HandState>());
        assert_eq!(HandState::from_bytes(&b).unwrap(), s);
        assert!(matches!(HandState::from_bytes(&b[1..]), Err(crate::WireError::Length { .. })));
    }

    #[test]
    fn validation_rejects_non_finite() {
        let mut g = GloveSample::default();
        assert!(g.validate().is_ok());
        g.encoders[4] = f64::NAN;
        assert_eq!(g.validate(), Err(SampleError::NonFinite("encoders")));
        let mut i = Intent { estimated: PoseMsg::default(), predicted: PoseMsg::default(), ..Intent::default() };
        assert!(i.validate().is_ok());
        i.predicted.position[0] = f64::INFINITY;
        assert!(i.validate().is_err());
    }

    #[test]
    fn enums_round_trip() {
        for m in [HandMode::Track, HandMode::Hold, HandMode::Idle] {
            assert_eq!(HandMode::from_u32(m as u32), Some(m));
        }
        assert_eq!(HandMode::from_u32(9), None);
        for s in [StageId::Master, StageId::Link, StageId::Slave, StageId::Record, StageId::Bridge] {
            assert_eq!(StageId::from_u32(s as u32), Some(s));
        }
    }
}
