//! A contact as the grasp-force program sees it.

use nalgebra::{Matrix3x4, Vector3};

use crate::finger::Finger;

/// One contact at the current instant, in world (palm) axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactState {
    /// The finger.
    pub finger: Finger,
    /// The contact point (m).
    pub point: Vector3<f64>,
    /// The object's outward unit normal at the contact.
    pub normal: Vector3<f64>,
    /// The 3 x 4 positional Jacobian of the fingertip over its chain.
    pub jacobian: Matrix3x4<f64>,
    /// The torque the grasp forces may use at each chain joint (N·m).
    pub torque_limit: [f64; 4],
}
