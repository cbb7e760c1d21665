//! The operator's intent from glove motion: the paper's Algorithm 2 and
//! its superposition of serial-chain kinematics.
//!
//! - [`Binding`]: which glove encoder drives which hand joints (TOML data;
//!   the Dexmo-to-Allegro binding ships in `bindings/`);
//! - [`IntentEstimator`]: `$'_o = pinv(J_o) J_HG q̇'`, integrated to the
//!   goal pose `T_o` (paper or SO(3) integration, rotation-only mode),
//!   allocation-free per sample, bad samples rejected and counted;
//! - [`rodrigues`], [`rotation_vector`]: the rotation maps.
//!
//! ```
//! use telehand_intent::{EstimatorConfig, IntentEstimator};
//! use telehand_msgs::{GloveSample, Header};
//!
//! let mut est = IntentEstimator::dexmo_allegro(EstimatorConfig::default())?;
//! let mut s = GloveSample::default();
//! s.encoders = telehand_intent::GLOVE_NEUTRAL;
//! for k in 0..10u64 {
//!     s.header = Header { seq: k, stamp_ns: k * 10_000_000 };
//!     s.encoders[1] += 0.01; // index flexion
//!     est.step(&s)?;
//! }
//! let intent = est.estimate().to_intent(0);
//! assert!(intent.validate().is_ok());
//! assert_eq!(est.counts().accepted, 10);
//! # Ok::<(), telehand_intent::IntentError>(())
//! ```
#![warn(missing_docs)]

mod binding;
mod calibration;
mod config;
mod counters;
mod error;
mod estimate;
mod estimator;
mod jitter;
mod rodrigues;

pub use binding::{Binding, ChainBinding, DEXMO_TO_ALLEGRO_TOML, JointBinding, ResolvedBinding};
pub use calibration::{
    CALIBRATION_FORMAT, CALIBRATION_VERSION, Calibration, CalibrationFit, Prompt, Routine, fit_matrix,
};
pub use config::{ALLEGRO_REFERENCE, ContactModel, EstimatorConfig, Integration};
pub use counters::RejectCounts;
pub use error::{IntentError, Result};
pub use estimate::Estimate;
pub use estimator::{GLOVE_TIPS, GLOVE_URDF, HAND_URDF, IntentEstimator};
pub use jitter::{JitterConfig, JitterFilter};
pub use rodrigues::{quaternion_xyzw, rodrigues, rotation_vector};

/// A glove configuration inside every encoder's range (fingers half
/// curled), for examples and tests.
pub const GLOVE_NEUTRAL: [f64; 11] = [0.0, 0.7, 0.0, 0.7, 0.0, 0.7, 0.0, 0.7, 0.6, 0.35, 0.3];
