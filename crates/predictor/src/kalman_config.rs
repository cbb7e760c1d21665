//! Configuration of the Kalman predictor.

use serde::{Deserialize, Serialize};

/// Noise parameters of [`Kalman`](crate::Kalman), in sample steps (dt = 1 sample).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KalmanConfig {
    /// Spectral density of the white jerk driving the model (rad²/sample⁵).
    pub process_noise: f64,
    /// Measurement noise variance (rad²).
    pub measurement_noise: f64,
    /// Initial variance of velocity (rad²/sample²) and acceleration (rad²/sample⁴).
    pub initial_rate_variance: f64,
    /// Largest lookahead answered.
    pub max_lookahead: usize,
}

impl Default for KalmanConfig {
    fn default() -> Self {
        Self { process_noise: 1e-7, measurement_noise: 1e-6, initial_rate_variance: 1e-2, max_lookahead: 20 }
    }
}
