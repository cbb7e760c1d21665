//! Configuration of the hand plant.

use serde::{Deserialize, Serialize};

/// Integration and contact parameters of [`crate::HandPlant`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantConfig {
    /// Longest integration substep (s); `step(tau, dt)` splits `dt` into
    /// equal substeps no longer than this (default 0.5 ms: 2 kHz).
    pub max_substep: f64,
    /// Stiffness (N/m) pulling each fingertip centre onto the rigid fit of
    /// the object: how the object resists squeezing (internal forces).
    pub contact_stiffness: f64,
    /// Damping (N·s/m) of that residual.
    pub contact_damping: f64,
    /// Apply the object's weight to the fingertips (minimum-norm share).
    pub object_weight: bool,
    /// Rotor inertia reflected through the gears added to the diagonal of
    /// `M` (kg·m²); the URDF has none, so 0 by default.
    pub armature: f64,
}

impl Default for PlantConfig {
    fn default() -> Self {
        Self { max_substep: 5e-4, contact_stiffness: 300.0, contact_damping: 1.0, object_weight: true, armature: 0.0 }
    }
}

impl PlantConfig {
    pub(crate) fn validate(&self) -> crate::Result<()> {
        let ok = self.max_substep.is_finite()
            && self.max_substep > 0.0
            && self.max_substep <= 1e-3
            && self.contact_stiffness >= 0.0
            && self.contact_damping >= 0.0
            && self.armature >= 0.0;
        if ok {
            Ok(())
        } else {
            Err(crate::ControllerError::InvalidConfig(format!("plant (max_substep must be in (0, 1 ms]): {self:?}")))
        }
    }
}
