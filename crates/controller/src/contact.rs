//! One fingertip contact of a grasp.

use nalgebra::Vector3;

use crate::finger::Finger;

/// A fingertip touching the object, in the **object frame**: under the
/// sticking-contact assumption these are constant while the grasp holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The finger.
    pub finger: Finger,
    /// The contact point on the object's surface.
    pub point: Vector3<f64>,
    /// The object's outward unit surface normal at the contact (pointing
    /// into the fingertip). The finger pushes along `−normal`.
    pub normal: Vector3<f64>,
    /// The fingertip sphere's centre: `point + r_tip · normal`.
    pub tip_centre: Vector3<f64>,
}
