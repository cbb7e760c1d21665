//! The robot model: an immutable kinematic tree with inertias and limits.

use std::path::Path;

use nalgebra::Vector3;

use crate::error::{KinematicsError, Result};
use crate::frame::{Frame, FrameId, FrameKind};
use crate::joint::{Joint, JointId};
use crate::spatial::Inertia;
use crate::urdf_loader;

/// A rigid-body tree loaded from URDF, in the manner of Pinocchio's `Model`:
/// constant after loading, shared by any number of [`crate::Data`]
/// workspaces.
///
/// Joint 0 is the universe. Joints are numbered depth first from the root
/// link, children in the order their joints appear in the URDF; every
/// movable joint has one coordinate, so `nq == nv` and joint `i` owns
/// coordinate `i - 1`.
#[derive(Clone, Debug)]
pub struct Model {
    /// The robot's name.
    pub name: String,
    /// Joints, the universe first.
    pub joints: Vec<Joint>,
    /// The inertia each joint moves (its body and everything fixed to it), in
    /// the joint frame. Entry 0 is the root link's inertia (it never moves).
    pub inertias: Vec<Inertia>,
    /// Named frames: every link, movable joint and fixed joint.
    pub frames: Vec<Frame>,
    /// Gravity as a linear acceleration in the world frame.
    pub gravity: Vector3<f64>,
    /// Number of configuration variables.
    pub nq: usize,
    /// Number of velocity variables.
    pub nv: usize,
    /// For each joint, the joints from the first below the universe down to
    /// it (its support), in order.
    pub(crate) supports: Vec<Vec<JointId>>,
    /// Where the model came from (file path or `<string>`), for messages.
    pub origin: String,
}

impl Model {
    /// Loads a URDF file.
    ///
    /// ```
    /// let model = telehand_kinematics::Model::from_urdf_file(
    ///     concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/allegro_hand_right.urdf"),
    /// ).unwrap();
    /// assert_eq!(model.nv, 16);
    /// ```
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text =
            std::fs::read_to_string(path).map_err(|error| KinematicsError::Io { path: path.to_path_buf(), error })?;
        urdf_loader::build(&text, &path.display().to_string())
    }

    /// Loads a URDF document from a string.
    pub fn from_urdf_str(text: &str) -> Result<Self> {
        urdf_loader::build(text, "<string>")
    }

    /// Number of joints including the universe.
    pub fn njoints(&self) -> usize {
        self.joints.len()
    }

    /// The names of the movable joints in `q` order.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.joints[1..].iter().map(|j| j.name.as_str())
    }

    /// The joint of that name.
    pub fn joint_id(&self, name: &str) -> Result<JointId> {
        self.joints.iter().position(|j| j.name == name).ok_or_else(|| self.unknown("joint", name))
    }

    /// The frame of that name. Link frames are preferred when a link and a
    /// joint share a name.
    pub fn frame_id(&self, name: &str) -> Result<FrameId> {
        self.frames
            .iter()
            .position(|f| f.name == name && f.kind == FrameKind::Body)
            .or_else(|| self.frames.iter().position(|f| f.name == name))
            .ok_or_else(|| self.unknown("frame", name))
    }

    /// The movable joints that move a frame, root first (the frame's serial
    /// chain).
    pub fn frame_support(&self, frame: FrameId) -> &[JointId] {
        &self.supports[self.frames[frame].parent_joint]
    }

    /// The `v` indices of a frame's serial chain, root first: the columns of
    /// [`crate::frame_jacobian`] that can be non-zero.
    pub fn chain_indices(&self, frame: FrameId) -> Vec<usize> {
        self.frame_support(frame).iter().map(|&j| self.joints[j].idx_v).collect()
    }

    /// Total mass including the root link (kg).
    pub fn total_mass(&self) -> f64 {
        self.inertias.iter().map(|y| y.mass).sum()
    }

    /// Lower position limits in `q` order.
    pub fn lower_limits(&self) -> Vec<f64> {
        self.joints[1..].iter().map(|j| j.limits.lower).collect()
    }

    /// Upper position limits in `q` order.
    pub fn upper_limits(&self) -> Vec<f64> {
        self.joints[1..].iter().map(|j| j.limits.upper).collect()
    }

    /// A configuration at the middle of every joint's range (0 for
    /// unbounded joints).
    pub fn neutral_mid_range(&self) -> Vec<f64> {
        self.joints[1..]
            .iter()
            .map(|j| {
                let (l, u) = (j.limits.lower, j.limits.upper);
                if l.is_finite() && u.is_finite() { 0.5 * (l + u) } else { 0.0 }
            })
            .collect()
    }

    fn unknown(&self, element: &'static str, name: &str) -> KinematicsError {
        KinematicsError::UnknownName { model: self.name.clone(), element, name: name.to_string() }
    }
}
