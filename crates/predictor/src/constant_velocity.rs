//! Constant-velocity extrapolation.

use crate::history::History;
use crate::predictor::check_finite;
use crate::{Predictor, PredictorError, Result};

/// θ̂(t+m) = θ(t) + m·v, with the velocity v (rad/sample) the least-squares
/// slope of the last `k` samples (`k = 2`: the last difference, the textbook
/// extrapolation; larger `k` averages out sensor noise at the cost of lag).
#[derive(Clone, Debug)]
pub struct ConstantVelocity {
    history: History,
    k: usize,
    max_lookahead: usize,
}

impl ConstantVelocity {
    /// Slope over the last `k >= 2` samples; lookaheads up to `max_lookahead`.
    pub fn new(k: usize, max_lookahead: usize) -> Result<Self> {
        if k < 2 {
            return Err(PredictorError::Config(format!("constant velocity needs k >= 2 samples, got {k}")));
        }
        Ok(Self { history: History::new(k), k, max_lookahead })
    }

    /// The velocity window k.
    pub fn k(&self) -> usize {
        self.k
    }

    /// Least-squares slope over the window (rad/sample).
    fn slope(&self) -> f64 {
        let k = self.k as f64;
        let mean_i = (k - 1.0) / 2.0;
        let newest = self.history.back(0);
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for j in 0..self.k {
            // sample j steps back sits at index k-1-j; values relative to the newest sample
            let i = (self.k - 1 - j) as f64 - mean_i;
            sxy += i * (self.history.back(j) - newest);
            sxx += i * i;
        }
        sxy / sxx
    }
}

impl Default for ConstantVelocity {
    /// k = 2 (last difference), lookaheads up to 20.
    fn default() -> Self {
        Self::new(2, 20).expect("k = 2 is valid")
    }
}

impl Predictor for ConstantVelocity {
    fn name(&self) -> &'static str {
        "constant-velocity"
    }
    fn max_lookahead(&self) -> usize {
        self.max_lookahead
    }
    fn min_samples(&self) -> usize {
        self.k
    }
    fn push(&mut self, _t_ns: u64, theta: f64) -> Result<()> {
        check_finite(theta)?;
        self.history.push(theta);
        Ok(())
    }
    fn predict(&mut self, m: usize) -> Option<f64> {
        if m == 0 || m > self.max_lookahead || !self.history.is_full() {
            return None;
        }
        Some(self.history.back(0) + m as f64 * self.slope())
    }
    fn reset(&mut self) {
        self.history.clear();
    }
    fn clone_boxed(&self) -> Box<dyn Predictor + Send> {
        Box::new(self.clone())
    }
}
