//! Control of a robot hand holding an object, after the control section and
//! Algorithm 1 of Ahmed et al. (the paper in `shared/paper/`), and a
//! simulated hand to run it on.
//!
//! - [`ResolvedRate`] (20 Hz): `ω_des = log(Rᵀ R_o)`, fingertip twists
//!   through `J_o`, joint rates through the damped pseudo-inverse of the
//!   fingertip Jacobians, `q_des += η q̇ Δt`, within the joint limits.
//! - [`Impedance`] (333 Hz to 1 kHz): `τ = K(q_des − q) + D(q̇_des − q̇)
//!   + M q̈_des + C + g + Jᵀ F`, clamped to the URDF efforts.
//! - [`GraspForceSolver`]: contact forces `F = pinv(G) W + null-space
//!   forces` from a clarabel second-order-cone program (friction cones,
//!   minimum normal force, joint torque limits).
//! - [`Watchdog`]: stale goal, hold and ease the grip; fresh goal, resume.
//! - [`HandController`] wires the four; [`HandPlant`] is the simulated
//!   hand (forward dynamics at ≥ 1 kHz) holding a [`StickingObject`].
//!
//! ```
//! use telehand_controller::prelude::*;
//! use telehand_kinematics::{Model, spatial::{Se3, so3::exp_so3}};
//! use nalgebra::Vector3;
//!
//! let model = Model::from_urdf_file(
//!     concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/allegro_hand_right.urdf"),
//! )?;
//! let object = ObjectModel::new(ObjectShape::Sphere { radius: 0.035 }, 0.05, 0.5);
//! let grasp = Grasp::tripod(&model, object)?;
//! let mut plant = HandPlant::with_grasp(model.clone(), &grasp, PlantConfig::default())?;
//! let mut ctrl = HandController::new(model, grasp.clone(), ControllerConfig::default())?;
//! // Goal: the reference pose turned 0.1 rad about the palm's z axis.
//! let start = plant.object_pose().unwrap();
//! let goal = Se3::new(exp_so3(&Vector3::new(0.0, 0.0, 0.1)) * start.rotation, start.translation);
//! for ms in 0..500 {
//!     let t = ms as f64 * 1e-3;
//!     ctrl.set_goal(&goal, t);
//!     let pose = plant.object_pose().unwrap();
//!     let tau = ctrl.step(t, plant.q(), plant.v(), &pose)?.to_vec();
//!     plant.step(&tau, 1e-3)?;
//! }
//! let err = ctrl.resolved_rate_output().orientation_error_body.norm();
//! assert!(err < 0.1, "{err}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]
// Numeric kernels index several parallel arrays by joint; iterators would obscure them.
#![allow(clippy::needless_range_loop)]

mod contact;
mod contact_state;
mod controller_config;
mod error;
mod finger;
mod finger_chain;
mod grasp;
mod grasp_force_config;
mod grasp_force_solver;
mod grasp_force_status;
mod grasp_forces;
mod hand_controller;
mod hand_plant;
mod hand_state;
mod impedance;
mod impedance_config;
mod object_model;
mod object_shape;
mod plant_config;
mod resolved_rate;
mod resolved_rate_config;
mod resolved_rate_output;
mod rigid_fit;
mod rotation_trial;
mod slip_compensation;
mod sticking_object;
mod tripod_barrier;
mod watchdog;
mod watchdog_config;
mod watchdog_state;

pub use contact::Contact;
pub use contact_state::ContactState;
pub use controller_config::ControllerConfig;
pub use error::{ControllerError, Result};
pub use finger::Finger;
pub use finger_chain::FingerChain;
pub use grasp::{
    ALONG_CYLINDER_PALM_SHIFT, BY_SHAPE_CENTRE, Grasp, GraspSpec, ROUND_PALM_SHIFT, TIP_RADIUS, TRIPOD_CENTRE,
    WIDE_TRIPOD_SPREAD,
};
pub use grasp_force_config::{GraspForceConfig, GraspForceMethod};
pub use grasp_force_solver::{GraspForceSolver, min_norm_contact_forces};
pub use grasp_force_status::GraspForceStatus;
pub use grasp_forces::GraspForces;
pub use hand_controller::HandController;
pub use hand_plant::HandPlant;
pub use hand_state::HandState;
pub use impedance::Impedance;
pub use impedance_config::ImpedanceConfig;
pub use object_model::ObjectModel;
pub use object_shape::ObjectShape;
pub use plant_config::PlantConfig;
pub use resolved_rate::ResolvedRate;
pub use resolved_rate_config::ResolvedRateConfig;
pub use resolved_rate_output::ResolvedRateOutput;
pub use rigid_fit::rigid_fit;
pub use rotation_trial::{RotationResult, RotationTrial};
pub use sticking_object::StickingObject;
pub use watchdog::Watchdog;
pub use watchdog_config::WatchdogConfig;
pub use watchdog_state::WatchdogState;

/// The common imports.
pub mod prelude {
    pub use crate::{
        ControllerConfig, Finger, Grasp, GraspForceSolver, GraspForceStatus, GraspSpec, HandController, HandPlant,
        Impedance, ObjectModel, ObjectShape, PlantConfig, ResolvedRate, Watchdog, WatchdogState,
    };
}
