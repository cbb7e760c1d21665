//! What the plant (or the hardware) reports.

use telehand_kinematics::spatial::Se3;

/// A snapshot of the hand: joint state, applied torque, object pose.
#[derive(Clone, Debug, PartialEq)]
pub struct HandState {
    /// Time (s).
    pub time: f64,
    /// Joint positions (rad, model `q` order).
    pub q: Vec<f64>,
    /// Joint velocities (rad/s).
    pub v: Vec<f64>,
    /// Applied joint torques after the effort clamp (N·m).
    pub tau: Vec<f64>,
    /// The object pose `T`, if an object is held.
    pub object_pose: Option<Se3>,
}
