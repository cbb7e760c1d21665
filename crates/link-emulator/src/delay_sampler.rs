//! Delay sampling (private): netem's shapes, empirical, trace, and the
//! Gaussian-copula correlation.

use rand::Rng;
use rand_distr::{Distribution as _, StandardNormal};

use crate::math::{
    NETEM_CLAMP, copula_latent_rho, normal_cdf, normal_quantile, pareto_normal_std_quantile, pareto_std_from_tail,
    pareto_std_quantile,
};
use crate::rng_util::open_unit;
use crate::{DelayConfig, Distribution, Nanos};

#[derive(Debug, Clone)]
enum Shape {
    Constant,
    Uniform,
    Normal,
    Pareto,
    ParetoNormal,
    /// Sorted samples in ms.
    Empirical(Vec<f64>),
    /// Delays in order, and the next index.
    Trace(Vec<Nanos>, usize),
}

#[derive(Debug, Clone)]
pub(crate) struct DelaySampler {
    shape: Shape,
    mean_ms: f64,
    jitter_ms: f64,
    min: Nanos,
    min_ms: f64,
    /// Latent AR(1) coefficient ρ′ and innovation scale √(1−ρ′²); `None`
    /// without correlation.
    ar: Option<(f64, f64)>,
    /// Latent state zₙ₋₁ (`None` before the first packet).
    z: Option<f64>,
}

impl DelaySampler {
    /// Builds the sampler; `cfg` must have been validated.
    pub(crate) fn new(cfg: &DelayConfig) -> Self {
        let shape = match cfg.distribution {
            _ if !cfg.distribution.uses_samples() && cfg.jitter_ms == 0.0 => Shape::Constant,
            Distribution::Uniform => Shape::Uniform,
            Distribution::Normal => Shape::Normal,
            Distribution::Pareto => Shape::Pareto,
            Distribution::ParetoNormal => Shape::ParetoNormal,
            Distribution::Empirical => {
                let mut s = cfg.samples_ms.clone();
                s.sort_by(f64::total_cmp);
                Shape::Empirical(s)
            }
            Distribution::Trace => {
                Shape::Trace(cfg.samples_ms.iter().map(|&ms| Nanos::from_millis_f64(ms)).collect(), 0)
            }
        };
        let mut s = DelaySampler {
            shape,
            mean_ms: cfg.mean_ms,
            jitter_ms: cfg.jitter_ms,
            min: Nanos::from_millis_f64(cfg.min_ms),
            min_ms: cfg.min_ms,
            ar: None,
            z: None,
        };
        let correlated = cfg.correlation > 0.0
            && !matches!(s.shape, Shape::Constant | Shape::Trace(..))
            && !(matches!(s.shape, Shape::Empirical(ref v) if v.len() < 2));
        if correlated {
            // Calibrate on the whole map z -> delay, floor included.
            let rho = copula_latent_rho(|z| s.delay_ms_from_z(z).max(s.min_ms), cfg.correlation);
            s.ar = Some((rho, (1.0 - rho * rho).max(0.0).sqrt()));
        }
        s
    }

    /// The delay floor.
    pub(crate) fn min(&self) -> Nanos {
        self.min
    }

    /// Untruncated delay in ms at quantile u.
    fn delay_ms_from_u(&self, u: f64) -> f64 {
        match &self.shape {
            Shape::Constant => self.mean_ms,
            Shape::Uniform => self.mean_ms + self.jitter_ms * (2.0 * u - 1.0),
            Shape::Normal => self.mean_ms + self.jitter_ms * normal_quantile(u),
            Shape::Pareto => self.mean_ms + self.jitter_ms * pareto_std_quantile(u),
            Shape::ParetoNormal => self.mean_ms + self.jitter_ms * pareto_normal_std_quantile(u),
            Shape::Empirical(s) => empirical_quantile(s, u),
            Shape::Trace(..) => unreachable!("trace has no quantile function"),
        }
    }

    /// Untruncated delay in ms from a standard normal latent value.
    fn delay_ms_from_z(&self, z: f64) -> f64 {
        match self.shape {
            Shape::Normal => self.mean_ms + self.jitter_ms * z,
            // Φ⁻¹(Φ(z)) = z, and 1 − Φ(z) = Φ(−z) without cancellation.
            Shape::Pareto => self.mean_ms + self.jitter_ms * pareto_std_from_tail(normal_cdf(-z)),
            Shape::ParetoNormal => {
                let q = 0.25 * z + 0.75 * pareto_std_from_tail(normal_cdf(-z));
                self.mean_ms + self.jitter_ms * q.clamp(-NETEM_CLAMP, NETEM_CLAMP)
            }
            _ => self.delay_ms_from_u(normal_cdf(z).clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON)),
        }
    }

    /// Samples the next delay; the flag says whether the floor raised it.
    #[inline]
    pub(crate) fn sample<R: Rng + ?Sized>(&mut self, rng: &mut R) -> (Nanos, bool) {
        let ms = match &mut self.shape {
            Shape::Constant => self.mean_ms,
            Shape::Trace(v, i) => {
                let d = v[*i];
                *i = (*i + 1) % v.len();
                return if d < self.min { (self.min, true) } else { (d, false) };
            }
            _ => match self.ar {
                None => match self.shape {
                    Shape::Normal => {
                        let z: f64 = StandardNormal.sample(rng);
                        self.mean_ms + self.jitter_ms * z
                    }
                    _ => self.delay_ms_from_u(open_unit(rng)),
                },
                Some((rho, innov)) => {
                    let e: f64 = StandardNormal.sample(rng);
                    let z = match self.z {
                        None => e,
                        Some(prev) => rho * prev + innov * e,
                    };
                    self.z = Some(z);
                    self.delay_ms_from_z(z)
                }
            },
        };
        if ms < self.min_ms || ms.is_nan() { (self.min, true) } else { (Nanos::from_millis_f64(ms), false) }
    }
}

/// Linear interpolation between order statistics: Q(k/(n−1)) = x₍ₖ₎.
fn empirical_quantile(sorted: &[f64], u: f64) -> f64 {
    if sorted.len() == 1 {
        return sorted[0];
    }
    let h = u * (sorted.len() - 1) as f64;
    let i = (h.floor() as usize).min(sorted.len() - 2);
    let f = h - i as f64;
    sorted[i] + f * (sorted[i + 1] - sorted[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empirical_quantile_interpolates() {
        let s = [1.0, 2.0, 4.0];
        assert_eq!(empirical_quantile(&s, 0.0), 1.0);
        assert_eq!(empirical_quantile(&s, 0.5), 2.0);
        assert_eq!(empirical_quantile(&s, 0.75), 3.0);
        assert_eq!(empirical_quantile(&s, 1.0), 4.0);
    }
}
