//! Correlated Bernoulli process (private).

use rand::Rng;

use crate::rng_util::bernoulli;

/// A 0/1 process with stationary rate `p` and lag-1 correlation `rho`:
/// the two-state Markov chain P(1|1) = p + ρ(1−p), P(1|0) = p(1−ρ).
#[derive(Debug, Clone)]
pub(crate) struct CorrelatedBernoulli {
    p: f64,
    after_hit: f64,
    after_miss: f64,
    last: Option<bool>,
}

impl CorrelatedBernoulli {
    pub(crate) fn new(p: f64, rho: f64) -> Self {
        CorrelatedBernoulli { p, after_hit: p + rho * (1.0 - p), after_miss: p * (1.0 - rho), last: None }
    }

    pub(crate) fn is_never(&self) -> bool {
        self.p <= 0.0
    }

    #[inline]
    pub(crate) fn sample<R: Rng + ?Sized>(&mut self, rng: &mut R) -> bool {
        if self.p <= 0.0 {
            return false;
        }
        let prob = match self.last {
            None => self.p,
            Some(true) => self.after_hit,
            Some(false) => self.after_miss,
        };
        let hit = bernoulli(rng, prob);
        self.last = Some(hit);
        hit
    }
}
