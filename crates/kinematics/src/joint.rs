//! Joints of the kinematic tree.

use nalgebra::{Matrix3, Vector3};

use crate::spatial::{Motion, Se3, exp_so3};

/// Index of a joint in [`crate::Model::joints`]. Joint 0 is the universe
/// (the fixed world), as in Pinocchio.
pub type JointId = usize;

/// The motion a joint allows. Every supported joint has one degree of
/// freedom; fixed URDF joints are merged into their parent body and become
/// frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    /// The universe: no motion (joint 0 only).
    Universe,
    /// Rotation about a unit axis in the joint frame. URDF `continuous`
    /// joints are revolute joints without position limits and, unlike in
    /// Pinocchio, keep one configuration variable (the angle) rather than
    /// (cos, sin).
    Revolute {
        /// Unit axis in the joint frame.
        axis: Vector3<f64>,
    },
    /// Translation along a unit axis in the joint frame.
    Prismatic {
        /// Unit axis in the joint frame.
        axis: Vector3<f64>,
    },
}

/// Position, velocity and effort limits of a joint, from URDF `<limit>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lowest position (rad or m); `-inf` for continuous joints.
    pub lower: f64,
    /// Highest position; `+inf` for continuous joints.
    pub upper: f64,
    /// Largest effort magnitude (N·m or N).
    pub effort: f64,
    /// Largest speed (rad/s or m/s).
    pub velocity: f64,
}

impl JointLimits {
    /// No limits at all (the universe).
    pub const NONE: Self =
        Self { lower: f64::NEG_INFINITY, upper: f64::INFINITY, effort: f64::INFINITY, velocity: f64::INFINITY };
}

/// URDF `<dynamics>`: viscous damping and Coulomb friction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointDynamics {
    /// Viscous damping (N·m·s/rad).
    pub damping: f64,
    /// Coulomb friction (N·m).
    pub friction: f64,
}

/// One joint of the tree and the body it moves.
#[derive(Clone, Debug)]
pub struct Joint {
    /// The URDF joint name (`universe` for joint 0).
    pub name: String,
    /// The motion it allows.
    pub kind: JointKind,
    /// The parent joint (0 for joints attached to the root link; the
    /// universe is its own parent).
    pub parent: JointId,
    /// The joint frame at zero position, in the parent joint's frame
    /// (Pinocchio's `jointPlacements`).
    pub placement: Se3,
    /// Index of its coordinate in `q` and `v` (unused for the universe).
    pub idx_v: usize,
    /// Limits.
    pub limits: JointLimits,
    /// Damping and friction.
    pub dynamics: JointDynamics,
    /// The URDF link this joint moves (the child link).
    pub child_link: String,
}

impl Joint {
    /// The joint's transform at position `q`.
    #[inline]
    pub fn transform(&self, q: f64) -> Se3 {
        match self.kind {
            JointKind::Universe => Se3::IDENTITY,
            JointKind::Revolute { axis } => Se3::from_rotation(rotation_about(&axis, q)),
            JointKind::Prismatic { axis } => Se3::from_translation(axis * q),
        }
    }

    /// The motion subspace `S`: the twist of unit joint velocity, in the
    /// joint frame.
    #[inline]
    pub fn motion_subspace(&self) -> Motion {
        match self.kind {
            JointKind::Universe => Motion::ZERO,
            JointKind::Revolute { axis } => Motion::new(Vector3::zeros(), axis),
            JointKind::Prismatic { axis } => Motion::new(axis, Vector3::zeros()),
        }
    }
}

/// The rotation by `angle` about a unit `axis`, written out directly for
/// the axis-aligned joints (every Allegro joint but the thumb's first),
/// Rodrigues otherwise.
#[inline]
fn rotation_about(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let aligned = |k: usize| axis[k].abs() == 1.0 && axis[(k + 1) % 3] == 0.0 && axis[(k + 2) % 3] == 0.0;
    for k in 0..3 {
        if aligned(k) {
            let (s, c) = (angle * axis[k]).sin_cos();
            return match k {
                0 => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
                1 => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
                _ => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
            };
        }
    }
    exp_so3(&(axis * angle))
}
