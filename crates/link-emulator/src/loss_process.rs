//! Loss processes (private): none, correlated random, Gilbert-Elliott.

use rand::Rng;

use crate::LossConfig;
use crate::bernoulli::CorrelatedBernoulli;
use crate::rng_util::bernoulli;

/// Why a message was lost.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LossKind {
    Random,
    Burst,
}

#[derive(Debug, Clone)]
pub(crate) enum LossProcess {
    None,
    Random(CorrelatedBernoulli),
    GilbertElliott {
        p: f64,
        r: f64,
        loss_bad: f64,
        loss_good: f64,
        /// `None` until the first packet draws the stationary start state.
        bad: Option<bool>,
    },
}

impl LossProcess {
    pub(crate) fn new(cfg: &LossConfig) -> Self {
        match *cfg {
            LossConfig::None => LossProcess::None,
            LossConfig::Random { probability, correlation } => {
                if probability <= 0.0 {
                    LossProcess::None
                } else {
                    LossProcess::Random(CorrelatedBernoulli::new(probability, correlation))
                }
            }
            LossConfig::GilbertElliott { p, r, one_minus_h, one_minus_k } => {
                LossProcess::GilbertElliott { p, r, loss_bad: one_minus_h, loss_good: one_minus_k, bad: None }
            }
        }
    }

    /// Decides the fate of the next message.
    #[inline]
    pub(crate) fn sample<R: Rng + ?Sized>(&mut self, rng: &mut R) -> Option<LossKind> {
        match self {
            LossProcess::None => None,
            LossProcess::Random(b) => b.sample(rng).then_some(LossKind::Random),
            LossProcess::GilbertElliott { p, r, loss_bad, loss_good, bad } => {
                let now_bad = match *bad {
                    // Stationary start: P(bad) = p / (p + r).
                    None => {
                        let pi_bad = if *p + *r > 0.0 { *p / (*p + *r) } else { 0.0 };
                        bernoulli(rng, pi_bad)
                    }
                    Some(true) => !bernoulli(rng, *r),
                    Some(false) => bernoulli(rng, *p),
                };
                *bad = Some(now_bad);
                if now_bad {
                    bernoulli(rng, *loss_bad).then_some(LossKind::Burst)
                } else {
                    bernoulli(rng, *loss_good).then_some(LossKind::Random)
                }
            }
        }
    }

    /// Whether the Gilbert-Elliott chain is in its bad state (tests).
    #[cfg(test)]
    pub(crate) fn in_bad_state(&self) -> bool {
        matches!(self, LossProcess::GilbertElliott { bad: Some(true), .. })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Bad-state sojourns are geometric with mean 1/r and the time spent in
    /// the bad state is p/(p+r), whatever the loss probabilities.
    #[test]
    fn gilbert_elliott_sojourn_and_occupancy() {
        let (p, r) = (0.05, 0.2);
        let mut lp = LossProcess::new(&LossConfig::GilbertElliott { p, r, one_minus_h: 0.3, one_minus_k: 0.01 });
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 400_000;
        let (mut bad_steps, mut sojourns, mut run) = (0u64, Vec::new(), 0u64);
        for _ in 0..n {
            lp.sample(&mut rng);
            if lp.in_bad_state() {
                bad_steps += 1;
                run += 1;
            } else if run > 0 {
                sojourns.push(run);
                run = 0;
            }
        }
        let occupancy = bad_steps as f64 / n as f64;
        let want = p / (p + r);
        // Markov chain: variance inflation (1+λ)/(1-λ) with λ = 1-p-r = 0.75 → 7;
        // 5 standard errors.
        let se = (want * (1.0 - want) / n as f64 * 7.0).sqrt();
        assert!((occupancy - want).abs() < 5.0 * se, "{occupancy} vs {want}");
        let mean = sojourns.iter().sum::<u64>() as f64 / sojourns.len() as f64;
        // Geometric(r): std = sqrt(1-r)/r; 5 standard errors of the mean.
        let se = (1.0 - r).sqrt() / r / (sojourns.len() as f64).sqrt();
        assert!((mean - 1.0 / r).abs() < 5.0 * se, "{mean} vs {}", 1.0 / r);
    }
}
