//! The held object under the sticking-contact assumption.

use nalgebra::Vector3;
use telehand_kinematics::spatial::{Motion, Se3, so3::log_so3};

use crate::grasp::Grasp;
use crate::rigid_fit::rigid_fit;

/// A **kinematic** object model: the fingertip contacts stick (no slip, no
/// rolling), so the object moves rigidly with them. Its pose is the
/// least-squares rigid fit of the current fingertip-sphere centres to
/// their positions in the object frame (from the reference grasp), and its
/// twist is the finite difference of that pose. It has no dynamics of its
/// own and never slips or drops; the MuJoCo simulator models those.
#[derive(Clone, Debug)]
pub struct StickingObject {
    tips_obj: [Vector3<f64>; 4],
    k: usize,
    pose: Se3,
    twist: Motion,
}

impl StickingObject {
    /// The object of `grasp`, at its reference pose.
    pub fn new(grasp: &Grasp) -> Self {
        let mut tips_obj = [Vector3::zeros(); 4];
        let k = grasp.contacts.len().min(4);
        for (t, c) in tips_obj.iter_mut().zip(&grasp.contacts) {
            *t = c.tip_centre;
        }
        Self { tips_obj, k, pose: grasp.reference_pose, twist: Motion::ZERO }
    }

    /// Refits the pose to the fingertip centres `tips` (world, contact
    /// order) after `dt` seconds.
    pub fn update(&mut self, tips: &[Vector3<f64>], dt: f64) {
        let new = rigid_fit(&self.tips_obj[..self.k], &tips[..self.k]);
        if dt > 0.0 {
            let w = self.pose.rotation * log_so3(&(self.pose.rotation.transpose() * new.rotation)) / dt;
            let v = (new.translation - self.pose.translation) / dt;
            self.twist = Motion::new(v, w);
        }
        self.pose = new;
    }

    /// The object pose `T` (object frame to palm frame): what the paper's
    /// camera reports.
    pub fn pose(&self) -> &Se3 {
        &self.pose
    }

    /// `[v; ω]` of the object centre, world axes (finite difference).
    pub fn twist(&self) -> &Motion {
        &self.twist
    }

    /// Where fingertip `i`'s centre would be if the contacts were exactly
    /// rigid with the object at its fitted pose.
    pub fn tip_target(&self, i: usize) -> Vector3<f64> {
        self.pose.transform_point(&self.tips_obj[i])
    }
}
