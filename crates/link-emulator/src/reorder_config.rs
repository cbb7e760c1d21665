use serde::{Deserialize, Serialize};

use crate::Result;
use crate::delay_config::unit;

/// Explicit reordering, netem's `reorder PROB [CORR] gap DISTANCE`.
///
/// After `gap − 1` packets with the normal delay, each packet is sent
/// "immediately" (with the delay floor [`DelayConfig::min_ms`](crate::DelayConfig::min_ms)
/// instead of a sampled delay) with `probability`, and the count restarts;
/// so the fraction sent immediately is P / (1 + (gap−1)·P), P for gap 1.
/// Such a packet overtakes those still in flight. Requires
/// [`DelayConfig::fifo`](crate::DelayConfig::fifo) = `false`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReorderConfig {
    /// Probability in [0, 1] that an eligible packet is sent immediately.
    pub probability: f64,
    /// Lag-1 correlation in [0, 1] of that choice.
    pub correlation: f64,
    /// Every `gap`-th packet is eligible (≥ 1).
    pub gap: u32,
}

impl Default for ReorderConfig {
    fn default() -> Self {
        ReorderConfig { probability: 0.0, correlation: 0.0, gap: 1 }
    }
}

impl ReorderConfig {
    /// Long-run fraction of packets sent immediately.
    pub fn immediate_rate(&self) -> f64 {
        let p = self.probability;
        if p == 0.0 { 0.0 } else { p / (1.0 + (self.gap.max(1) - 1) as f64 * p) }
    }

    pub(crate) fn validate(&self) -> Result<()> {
        unit("reorder.probability", self.probability)?;
        unit("reorder.correlation", self.correlation)?;
        if self.gap == 0 {
            return Err(crate::Error::invalid("reorder.gap", 0, "must be >= 1"));
        }
        Ok(())
    }
}
