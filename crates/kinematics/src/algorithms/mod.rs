//! The rigid-body algorithms. Each takes the [`crate::Model`], a
//! [`crate::Data`] workspace and slices, and allocates nothing.

mod crba;
mod forward_dynamics;
mod forward_kinematics;
mod jacobian;
mod rnea;

pub use crba::crba;
pub use forward_dynamics::{cholesky_in_place, cholesky_solve_in_place, forward_dynamics};
pub use forward_kinematics::{forward_kinematics, frames_forward_kinematics, update_frame_placements};
pub use jacobian::{ReferenceFrame, frame_chain_jacobian, frame_jacobian};
pub use rnea::{compute_generalized_gravity, coriolis_torque, nonlinear_effects, rnea};
