//! Configuration of the impedance loop.

use serde::{Deserialize, Serialize};

/// Joint-space impedance gains. `stiffness[k]` and `damping[k]` apply to the
/// k-th joint of every chain (root first), so the light distal links get
/// lighter gains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImpedanceConfig {
    /// Loop rate (Hz); the paper runs it at 333 Hz.
    pub rate_hz: f64,
    /// K per chain joint (N·m/rad).
    pub stiffness: [f64; 4],
    /// D per chain joint (N·m·s/rad).
    pub damping: [f64; 4],
    /// Add the feed-forward `M q̈_des + C(q_des, q̇_des) q̇_des + g(q_des)`.
    pub feed_forward: bool,
    /// Fraction of each URDF effort limit the output may use.
    pub effort_fraction: f64,
    /// Joint friction feed-forward: this fraction `c` of each joint's URDF
    /// `<dynamics damping friction>` is added for the desired motion,
    /// `c · (b · q̇_des + f · tanh(q̇_des / friction_velocity))` (0: off,
    /// the paper's law). Without it a joint trails its reference by the
    /// spring error `K (q_des − q)` that overcomes the friction, which
    /// delays every motion.
    pub friction_compensation: f64,
    /// Joint speed (rad/s) at which the compensation reaches 76 % of its
    /// full value (the tanh's scale), so it fades smoothly to zero at rest.
    pub friction_velocity: f64,
}

impl Default for ImpedanceConfig {
    fn default() -> Self {
        Self {
            rate_hz: 333.0,
            stiffness: [1.5, 1.5, 1.0, 0.6],
            damping: [0.002, 0.002, 0.001, 0.0002],
            feed_forward: true,
            effort_fraction: 1.0,
            friction_compensation: 0.0,
            friction_velocity: 0.05,
        }
    }
}

impl ImpedanceConfig {
    pub(crate) fn validate(&self) -> crate::Result<()> {
        let ok = self.rate_hz.is_finite()
            && self.rate_hz > 0.0
            && self.stiffness.iter().chain(self.damping.iter()).all(|x| x.is_finite() && *x >= 0.0)
            && self.effort_fraction > 0.0
            && self.effort_fraction <= 1.0
            && (0.0..=1.0).contains(&self.friction_compensation)
            && self.friction_velocity.is_finite()
            && self.friction_velocity > 0.0;
        if ok { Ok(()) } else { Err(crate::ControllerError::InvalidConfig(format!("impedance: {self:?}"))) }
    }
}
