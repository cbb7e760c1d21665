use serde::{Deserialize, Serialize};

use crate::Result;
use crate::delay_config::unit;

/// A per-packet random event (duplication, corruption): probability and
/// lag-1 correlation.
///
/// With correlation ρ the event indicator is a two-state Markov chain whose
/// stationary rate is exactly `probability` and whose lag-1 correlation is
/// exactly ρ (see [`LossConfig::Random`](crate::LossConfig::Random)).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EventConfig {
    /// Probability in [0, 1] per packet.
    pub probability: f64,
    /// Lag-1 correlation in [0, 1].
    pub correlation: f64,
}

impl EventConfig {
    pub(crate) fn validate(&self, section: &str) -> Result<()> {
        unit(&format!("{section}.probability"), self.probability)?;
        unit(&format!("{section}.correlation"), self.correlation)
    }
}
