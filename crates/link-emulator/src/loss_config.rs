use serde::{Deserialize, Serialize};

use crate::Result;
use crate::delay_config::unit;

/// Packet loss model.
///
/// In TOML the `model` key picks the variant:
///
/// ```toml
/// [loss]
/// model = "random"          # or "none", "gilbert-elliott"
/// probability = 0.001
/// correlation = 0.0
/// ```
///
/// Loss is decided once per pushed message, before duplication, so the
/// loss rate is exactly the configured one (netem instead cancels a
/// duplicate against a loss, which makes both rates depend on each other).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
#[non_exhaustive]
pub enum LossConfig {
    /// Nothing is lost.
    #[default]
    None,
    /// Each message is lost with `probability`.
    ///
    /// With `correlation` ρ > 0 the loss indicator is a two-state Markov
    /// chain with P(lost | previous lost) = p + ρ(1−p) and
    /// P(lost | previous kept) = p(1−ρ): its stationary loss rate is exactly
    /// p and the lag-1 correlation of the indicator is exactly ρ (mean loss
    /// burst 1/((1−p)(1−ρ))). netem's blend of uniforms instead lowers the
    /// loss rate below p. Losses are counted as `lost_random`.
    Random {
        /// Loss probability in [0, 1].
        probability: f64,
        /// Lag-1 correlation of the loss indicator in [0, 1].
        #[serde(default)]
        correlation: f64,
    },
    /// Gilbert-Elliott two-state loss, netem's `loss gemodel p r 1-h 1-k`.
    ///
    /// The meaning of each parameter, stated once because netem's
    /// documentation and code disagree on it over the years:
    /// - `p` = P(good → bad) per packet,
    /// - `r` = P(bad → good) per packet,
    /// - `one_minus_h` = P(loss | bad state) (netem's 1−h; h is the
    ///   probability of *delivery* in the bad state),
    /// - `one_minus_k` = P(loss | good state) (netem's 1−k).
    ///
    /// Each packet first makes the state transition, then is lost with the
    /// new state's probability (netem's order). The chain starts in its
    /// stationary distribution, P(bad) = p/(p+r), so the loss rate is
    /// (p·(1−h) + r·(1−k)) / (p + r) from the first packet and the mean
    /// time in the bad state is 1/r packets. Losses in the bad state are
    /// counted as `lost_burst`, in the good state as `lost_random`.
    /// `p = 1−r`, `one_minus_h = 1`, `one_minus_k = 0` is plain Bernoulli;
    /// `one_minus_h = 1`, `one_minus_k = 0` is the simple Gilbert model.
    GilbertElliott {
        /// P(good → bad) per packet.
        p: f64,
        /// P(bad → good) per packet.
        r: f64,
        /// Loss probability in the bad state (netem's 1−h).
        one_minus_h: f64,
        /// Loss probability in the good state (netem's 1−k).
        #[serde(default)]
        one_minus_k: f64,
    },
}

impl LossConfig {
    /// The long-run fraction of messages lost, from the parameters.
    pub fn stationary_loss_rate(&self) -> f64 {
        match *self {
            LossConfig::None => 0.0,
            LossConfig::Random { probability, .. } => probability,
            LossConfig::GilbertElliott { p, r, one_minus_h, one_minus_k } => {
                if p + r == 0.0 {
                    one_minus_k
                } else {
                    (p * one_minus_h + r * one_minus_k) / (p + r)
                }
            }
        }
    }

    pub(crate) fn validate(&self) -> Result<()> {
        match *self {
            LossConfig::None => Ok(()),
            LossConfig::Random { probability, correlation } => {
                unit("loss.probability", probability)?;
                unit("loss.correlation", correlation)
            }
            LossConfig::GilbertElliott { p, r, one_minus_h, one_minus_k } => {
                unit("loss.p", p)?;
                unit("loss.r", r)?;
                unit("loss.one_minus_h", one_minus_h)?;
                unit("loss.one_minus_k", one_minus_k)
            }
        }
    }
}
