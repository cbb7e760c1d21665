use serde::{Deserialize, Serialize};

/// Shape of the one-way delay distribution, as in `tc netem delay … distribution …`.
///
/// For the parametric shapes the delay is `mean_ms + jitter_ms · Q(u)`,
/// where `u` is uniform on (0, 1) (or, with correlation, the Gaussian
/// copula's uniform, see [`DelayConfig::correlation`](crate::DelayConfig::correlation))
/// and `Q` is the shape's standardised quantile function:
///
/// | shape | Q(u) | mean, std of Q |
/// |---|---|---|
/// | `uniform` | 2u − 1 (so mean ± jitter) | 0, 1/√3 |
/// | `normal` | Φ⁻¹(u) (jitter is the standard deviation) | 0, 1 |
/// | `pareto` | min(4, ((1−u)^(−1/3) − 1.5)·4/3) | −2/(3·4.5²), see below |
/// | `paretonormal` | clamp(0.25·Φ⁻¹(u) + 0.75·pareto(u), −4, 4) | numerical |
///
/// `pareto` and `paretonormal` are netem's tables (iproute2
/// `netem/pareto.c`, `netem/paretonormal.c`) written as functions: netem's
/// Pareto has shape a = 3, is shifted and scaled by (X − 1.5)·4/3 and its
/// table saturates at 32767/8192 ≈ 4 jitter units; so the standardised
/// value X = (1−u)^(−1/3) is capped at c = 4.5, which gives E[Q] = −2/(3c²)
/// and E[Q²] = (16/9)(3/4 − 2/c + 3/(2c²)) (std ≈ 0.821, not 1). netem's
/// paretonormal is *not* a mixture of distributions: its table at index i
/// is (normal[i] + 3·pareto[i]) / 4, a blend of the two quantile functions
/// at the same u, which is what is implemented here.
///
/// `empirical` draws from measured delays (linear interpolation between
/// order statistics, so Q(u) at u = k/(n−1) is the k-th smallest sample);
/// `trace` replays measured delays in order and loops. Both take their
/// samples from [`DelayConfig::samples_ms`](crate::DelayConfig::samples_ms)
/// or a CSV file ([`DelayConfig::csv`](crate::DelayConfig::csv)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Distribution {
    /// Uniform on `mean ± jitter`.
    Uniform,
    /// Normal with standard deviation `jitter`.
    #[default]
    Normal,
    /// netem's Pareto table (shape 3), see above.
    Pareto,
    /// netem's pareto-normal table, see above.
    #[serde(rename = "paretonormal")]
    ParetoNormal,
    /// Samples drawn from measured delays.
    Empirical,
    /// Measured delays replayed in order, looping.
    Trace,
}

impl Distribution {
    /// The name used in TOML.
    pub fn name(self) -> &'static str {
        match self {
            Distribution::Uniform => "uniform",
            Distribution::Normal => "normal",
            Distribution::Pareto => "pareto",
            Distribution::ParetoNormal => "paretonormal",
            Distribution::Empirical => "empirical",
            Distribution::Trace => "trace",
        }
    }

    /// Whether the shape takes its delays from samples (empirical, trace).
    pub fn uses_samples(self) -> bool {
        matches!(self, Distribution::Empirical | Distribution::Trace)
    }
}
