//! Configuration of the goal watchdog.

use serde::{Deserialize, Serialize};

/// When a goal counts as stale and how the grip eases.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WatchdogConfig {
    /// A goal older than this (s) is stale: the hand holds its pose.
    pub timeout: f64,
    /// The grip (a fraction of the full minimum normal force) to ease to
    /// while holding.
    pub safe_grip: f64,
    /// Time (s) to ramp the grip between full and safe, either way.
    pub ramp_time: f64,
}

impl Default for WatchdogConfig {
    fn default() -> Self {
        Self { timeout: 0.1, safe_grip: 0.5, ramp_time: 0.5 }
    }
}

impl WatchdogConfig {
    pub(crate) fn validate(&self) -> crate::Result<()> {
        let ok = self.timeout.is_finite()
            && self.timeout > 0.0
            && (0.0..=1.0).contains(&self.safe_grip)
            && self.ramp_time.is_finite()
            && self.ramp_time >= 0.0;
        if ok { Ok(()) } else { Err(crate::ControllerError::InvalidConfig(format!("watchdog: {self:?}"))) }
    }
}
