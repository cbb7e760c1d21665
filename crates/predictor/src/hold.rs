//! Hold: no prediction.

use crate::predictor::check_finite;
use crate::{Predictor, Result};

/// Predicts that θ stays where it is: θ̂(t+m) = θ(t). The "no prediction"
/// reference every other predictor must beat.
#[derive(Clone, Debug)]
pub struct Hold {
    last: Option<f64>,
    max_lookahead: usize,
}

impl Hold {
    /// A hold predictor answering lookaheads up to `max_lookahead`.
    pub fn new(max_lookahead: usize) -> Self {
        Self { last: None, max_lookahead }
    }
}

impl Default for Hold {
    /// Lookaheads up to 20, like the shipped models.
    fn default() -> Self {
        Self::new(20)
    }
}

impl Predictor for Hold {
    fn name(&self) -> &'static str {
        "hold"
    }
    fn max_lookahead(&self) -> usize {
        self.max_lookahead
    }
    fn min_samples(&self) -> usize {
        1
    }
    fn push(&mut self, _t_ns: u64, theta: f64) -> Result<()> {
        check_finite(theta)?;
        self.last = Some(theta);
        Ok(())
    }
    fn predict(&mut self, m: usize) -> Option<f64> {
        if m == 0 || m > self.max_lookahead { None } else { self.last }
    }
    fn reset(&mut self) {
        self.last = None;
    }
    fn clone_boxed(&self) -> Box<dyn Predictor + Send> {
        Box::new(self.clone())
    }
}
