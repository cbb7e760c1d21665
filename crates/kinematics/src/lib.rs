//! Robot models and rigid-body algorithms for telehand, in the manner of
//! Pinocchio: a constant [`Model`] loaded from URDF, a preallocated
//! [`Data`] workspace, and free functions that fill it.
//!
//! - forward kinematics of every joint and named frame,
//! - 6 x nv geometric frame Jacobians ([`ReferenceFrame::World`],
//!   [`ReferenceFrame::LocalWorldAligned`], [`ReferenceFrame::Local`]) and
//!   per serial chain,
//! - inverse dynamics (RNEA), the mass matrix (CRBA), gravity, Coriolis and
//!   non-linear effects, forward dynamics,
//! - SO(3)/SE(3) maps ([`spatial`]) and pseudo-inverses ([`linalg`]).
//!
//! Twists are `[v; ω]`, linear part first, and gravity is `(0, 0, −9.81)`,
//! both as in Pinocchio, whose results the tests match to 1e-9.
//!
//! ```
//! use telehand_kinematics::prelude::*;
//!
//! let model = Model::from_urdf_file(
//!     concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/allegro_hand_right.urdf"),
//! )?;
//! let mut data = Data::new(&model);
//! let q = model.neutral_mid_range();
//! frames_forward_kinematics(&model, &mut data, &q)?;
//! let tip = model.frame_id("index_tip")?;
//! let mut j = nalgebra::DMatrix::zeros(6, model.nv);
//! frame_jacobian(&model, &data, tip, ReferenceFrame::LocalWorldAligned, j.as_view_mut())?;
//! let tau = rnea(&model, &mut data, &q, &vec![0.0; model.nv], &vec![0.0; model.nv])?;
//! assert_eq!(tau.len(), 16);
//! # Ok::<(), telehand_kinematics::KinematicsError>(())
//! ```
#![warn(missing_docs)]

mod algorithms;
mod data;
mod error;
mod frame;
mod joint;
pub mod linalg;
mod model;
pub mod spatial;
mod urdf_loader;

pub use algorithms::{
    ReferenceFrame, cholesky_in_place, cholesky_solve_in_place, compute_generalized_gravity, coriolis_torque, crba,
    forward_dynamics, forward_kinematics, frame_chain_jacobian, frame_jacobian, frames_forward_kinematics,
    nonlinear_effects, rnea, update_frame_placements,
};
pub use data::Data;
pub use error::{KinematicsError, Result};
pub use frame::{Frame, FrameId, FrameKind};
pub use joint::{Joint, JointDynamics, JointId, JointKind, JointLimits};
pub use model::Model;

/// The common imports.
pub mod prelude {
    pub use crate::spatial::{Force, Inertia, Motion, Se3};
    pub use crate::{
        Data, FrameId, JointId, KinematicsError, Model, ReferenceFrame, compute_generalized_gravity, crba,
        forward_dynamics, frame_jacobian, frames_forward_kinematics, nonlinear_effects, rnea,
    };
}
