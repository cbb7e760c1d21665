//! Intent predictors for telehand: θ(t) per axis in, θ̂(t+m) out.
//!
//! The paper's attention-based CNN encoder and its LSTM benchmark, trained
//! in `python/telehand_train` and loaded from safetensors files in
//! `models/`, run here in pure Rust (no libtorch, no ONNX runtime) with
//! preallocated buffers; beside them the baselines constant velocity,
//! Kalman (constant acceleration) and hold. All implement [`Predictor`].
//!
//! ```
//! use telehand_predictor::{ConstantVelocity, Predictor};
//!
//! let mut p = ConstantVelocity::new(2, 20)?;
//! for (i, t_ns) in (0..10u64).map(|i| i * 10_000_000).enumerate() {
//!     p.push(t_ns, 0.01 * i as f64)?; // a ramp at 0.01 rad/sample
//! }
//! let ahead = p.predict(5).unwrap(); // θ̂(t+5)
//! assert!((ahead - 0.14).abs() < 1e-12);
//! # Ok::<(), telehand_predictor::PredictorError>(())
//! ```
//!
//! A trained model of the three axes (the daemon's use: θx, θy, θz in,
//! one forward pass per sample):
//!
//! ```no_run
//! use telehand_predictor::{IntentPredictor, load_intent_predictor};
//!
//! let mut p = load_intent_predictor("models/attention_cnn.safetensors")?;
//! p.push(0, [0.0, 0.1, 0.2])?;
//! let theta_pr: Option<[f64; 3]> = p.predict(10); // None until 20 samples are in
//! # Ok::<(), telehand_predictor::PredictorError>(())
//! ```
//!
//! A one-channel model (one axis, [`Predictor`]) runs once per axis in
//! [`AxisPredictors`]; `load_intent_predictor` does that for such files.
//!
//! Normalisation (identical to `python/telehand_train/normalise.py`): the
//! window of the last r samples minus its last sample, per channel, divided
//! by the fixed `scale` of the metadata; the network's outputs are
//! multiplied by `scale` and added to the base (hold or constant velocity)
//! of their channel. Predictions thus move with the signal's offset
//! exactly. See `docs/predictor.md`.
#![warn(missing_docs)]

mod attention_cnn;
mod attention_cnn_fixed;
mod axis_predictors;
mod checksum;
mod constant_velocity;
mod error;
mod history;
mod hold;
mod kalman;
mod kalman_config;
mod load;
mod lstm;
mod model_meta;
mod nn;
mod predictor;
mod weights;

pub use attention_cnn::AttentionCnn;
pub use axis_predictors::AxisPredictors;
pub use checksum::{CHECKSUM_KEY, content_checksum};
pub use constant_velocity::ConstantVelocity;
pub use error::{PredictorError, Result};
pub use hold::Hold;
pub use kalman::Kalman;
pub use kalman_config::KalmanConfig;
pub use load::{load_intent_predictor, load_intent_predictor_bytes, load_predictor, load_predictor_bytes};
pub use lstm::Lstm;
pub use model_meta::ModelMeta;
pub use predictor::{IntentPredictor, Predictor};
