//! The estimator's output.

use nalgebra::{Matrix3, Vector3};
use telehand_msgs::{Header, Intent, PoseMsg};

use crate::rodrigues::quaternion_xyzw;

/// The operator's intent at one glove sample: the object's goal pose
/// `T_o = [R d; 0 1]` in the hand's palm frame, the integrated angles θ
/// and the object twist `$'_o = [v; ω]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Sequence number of the glove sample.
    pub seq: u64,
    /// Its time stamp (ns).
    pub stamp_ns: u64,
    /// Time since the previous accepted sample (s); 0 at an anchor.
    pub dt: f64,
    /// Rotation angles (rad): θ integrated (paper) or log R (SO(3)).
    pub theta: Vector3<f64>,
    /// Goal rotation R.
    pub rotation: Matrix3<f64>,
    /// Goal displacement d (m); 0 in rotation-only mode.
    pub displacement: Vector3<f64>,
    /// Object angular velocity ω (rad/s).
    pub omega: Vector3<f64>,
    /// Object linear velocity v (m/s); 0 in rotation-only mode.
    pub velocity: Vector3<f64>,
    /// How far (s) the jitter filter's output has trailed the encoders
    /// while they moved, measured over the last second
    /// ([`crate::JitterFilter::measured_lag_s`]); 0 when off. The master
    /// reaches that much further ahead, so the filter costs no delay.
    pub filter_lag_s: f64,
}

impl Default for Estimate {
    fn default() -> Self {
        Self {
            seq: 0,
            stamp_ns: 0,
            dt: 0.0,
            theta: Vector3::zeros(),
            rotation: Matrix3::identity(),
            displacement: Vector3::zeros(),
            omega: Vector3::zeros(),
            velocity: Vector3::zeros(),
            filter_lag_s: 0.0,
        }
    }
}

impl Estimate {
    /// The goal pose as a message.
    pub fn pose(&self) -> PoseMsg {
        PoseMsg { position: self.displacement.into(), orientation: quaternion_xyzw(&self.rotation) }
    }

    /// An [`Intent`] message carrying this estimate, not predicted
    /// (`predicted = estimated`, `is_predicted = 0`); the predictor fills
    /// the prediction fields later.
    pub fn to_intent(&self, seq: u64) -> Intent {
        let pose = self.pose();
        Intent {
            header: Header { seq, stamp_ns: self.stamp_ns },
            glove_seq: self.seq,
            lookahead_ns: 0,
            estimated: pose,
            predicted: pose,
            theta: self.theta.into(),
            theta_predicted: self.theta.into(),
            lookahead_steps: 0,
            is_predicted: 0,
            omega: self.omega.into(),
            horizon: [[0.0; 3]; telehand_msgs::INTENT_HORIZON],
            horizon_period_ns: 0,
            horizon_len: 0,
            reserved: 0,
        }
    }
}
