//! Kalman filter with a constant-acceleration model.

use crate::predictor::check_finite;
use crate::{KalmanConfig, Predictor, PredictorError, Result};

/// A Kalman filter on state (θ, θ', θ'') with constant acceleration between
/// samples and white-jerk process noise; predicts θ̂(t+m) = θ + m θ' + m²/2 θ''
/// from the filtered state. The first sample initialises θ with zero rates.
#[derive(Clone, Debug)]
pub struct Kalman {
    cfg: KalmanConfig,
    x: [f64; 3],
    p: [[f64; 3]; 3],
    q: [[f64; 3]; 3],
    n: usize,
}

impl Kalman {
    /// A filter with the given noise parameters (all must be finite and positive).
    pub fn new(cfg: KalmanConfig) -> Result<Self> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !(ok(cfg.process_noise) && ok(cfg.measurement_noise) && ok(cfg.initial_rate_variance)) {
            return Err(PredictorError::Config(format!("Kalman noise parameters must be positive: {cfg:?}")));
        }
        let s = cfg.process_noise;
        let q = [[s / 20.0, s / 8.0, s / 6.0], [s / 8.0, s / 3.0, s / 2.0], [s / 6.0, s / 2.0, s]];
        Ok(Self { cfg, x: [0.0; 3], p: [[0.0; 3]; 3], q, n: 0 })
    }

    /// The configuration.
    pub fn config(&self) -> &KalmanConfig {
        &self.cfg
    }

    /// The filtered state (θ, θ', θ'') after the last sample.
    pub fn state(&self) -> [f64; 3] {
        self.x
    }
}

impl Default for Kalman {
    fn default() -> Self {
        Self::new(KalmanConfig::default()).expect("defaults are valid")
    }
}

impl Predictor for Kalman {
    fn name(&self) -> &'static str {
        "kalman-ca"
    }
    fn max_lookahead(&self) -> usize {
        self.cfg.max_lookahead
    }
    fn min_samples(&self) -> usize {
        1
    }
    #[allow(clippy::needless_range_loop)] // 3x3 matrix algebra reads best indexed
    fn push(&mut self, _t_ns: u64, z: f64) -> Result<()> {
        check_finite(z)?;
        if self.n == 0 {
            let v = self.cfg.initial_rate_variance;
            self.x = [z, 0.0, 0.0];
            self.p = [[self.cfg.measurement_noise, 0.0, 0.0], [0.0, v, 0.0], [0.0, 0.0, v]];
            self.n = 1;
            return Ok(());
        }
        // predict: x = F x, P = F P F^T + Q, F = [[1,1,1/2],[0,1,1],[0,0,1]]
        let f = [[1.0, 1.0, 0.5], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]];
        let x = self.x;
        self.x = [x[0] + x[1] + 0.5 * x[2], x[1] + x[2], x[2]];
        let mut fp = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                fp[i][j] = (0..3).map(|k| f[i][k] * self.p[k][j]).sum();
            }
        }
        for i in 0..3 {
            for j in 0..3 {
                self.p[i][j] = (0..3).map(|k| fp[i][k] * f[j][k]).sum::<f64>() + self.q[i][j];
            }
        }
        // update with H = [1, 0, 0]
        let s = self.p[0][0] + self.cfg.measurement_noise;
        let k = [self.p[0][0] / s, self.p[1][0] / s, self.p[2][0] / s];
        let y = z - self.x[0];
        for i in 0..3 {
            self.x[i] += k[i] * y;
        }
        let p0 = self.p[0];
        for i in 0..3 {
            for j in 0..3 {
                self.p[i][j] -= k[i] * p0[j];
            }
        }
        // keep P symmetric against rounding
        for i in 0..3 {
            for j in 0..i {
                let v = 0.5 * (self.p[i][j] + self.p[j][i]);
                self.p[i][j] = v;
                self.p[j][i] = v;
            }
        }
        self.n += 1;
        Ok(())
    }
    fn predict(&mut self, m: usize) -> Option<f64> {
        if m == 0 || m > self.cfg.max_lookahead || self.n == 0 {
            return None;
        }
        let m = m as f64;
        Some(self.x[0] + m * self.x[1] + 0.5 * m * m * self.x[2])
    }
    fn reset(&mut self) {
        self.n = 0;
    }
    fn clone_boxed(&self) -> Box<dyn Predictor + Send> {
        Box::new(self.clone())
    }
}
