//! Named frames attached to joints.

use crate::joint::JointId;
use crate::spatial::Se3;

/// Index of a frame in [`crate::Model::frames`].
pub type FrameId = usize;

/// What a frame stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// A URDF link.
    Body,
    /// A movable URDF joint (at the joint's origin).
    Joint,
    /// A fixed URDF joint (merged into its parent body).
    FixedJoint,
}

/// A named frame rigidly attached to a joint.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The URDF link or joint name.
    pub name: String,
    /// What it stands for.
    pub kind: FrameKind,
    /// The joint it moves with.
    pub parent_joint: JointId,
    /// Its pose in the parent joint's frame.
    pub placement: Se3,
}
