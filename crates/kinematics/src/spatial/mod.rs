//! Spatial algebra: SO(3)/SE(3) maps and the spatial vectors the algorithms
//! use (twists, wrenches, inertias), with the linear part first as in
//! Pinocchio.

mod force;
mod inertia;
mod motion;
mod se3;
pub mod so3;

pub use force::Force;
pub use inertia::Inertia;
pub use motion::Motion;
pub use se3::Se3;
pub use so3::{exp_so3, log_so3, skew};
