//! Configuration of the whole controller.

use serde::{Deserialize, Serialize};

use crate::grasp_force_config::GraspForceConfig;
use crate::impedance_config::ImpedanceConfig;
use crate::resolved_rate_config::ResolvedRateConfig;
use crate::watchdog_config::WatchdogConfig;

/// Everything [`crate::HandController`] needs, loadable from TOML.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerConfig {
    /// Resolved-rate loop (Algorithm 1).
    pub resolved_rate: ResolvedRateConfig,
    /// Impedance loop.
    pub impedance: ImpedanceConfig,
    /// Grasp forces.
    pub grasp_force: GraspForceConfig,
    /// Goal watchdog.
    pub watchdog: WatchdogConfig,
    /// Add the grasp forces' joint torques `Jᵀ F` to the impedance output.
    pub grasp_forces_enabled: bool,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self {
            resolved_rate: ResolvedRateConfig::default(),
            impedance: ImpedanceConfig::default(),
            grasp_force: GraspForceConfig::default(),
            watchdog: WatchdogConfig::default(),
            grasp_forces_enabled: true,
        }
    }
}

impl ControllerConfig {
    /// Parses TOML (unknown keys are errors; missing keys take defaults).
    pub fn from_toml_str(text: &str) -> crate::Result<Self> {
        toml::from_str(text).map_err(|e| crate::ControllerError::InvalidConfig(e.to_string()))
    }

    /// The configuration as TOML (for printing the default file).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Checks every value.
    pub fn validate(&self) -> crate::Result<()> {
        self.resolved_rate.validate()?;
        self.impedance.validate()?;
        self.grasp_force.validate()?;
        self.watchdog.validate()
    }
}
