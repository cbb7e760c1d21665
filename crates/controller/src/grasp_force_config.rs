//! Configuration of the grasp-force program.

use serde::{Deserialize, Serialize};

/// Which solver runs the grasp-force program.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GraspForceMethod {
    /// Three contacts: a barrier method in the null space of G (fast,
    /// allocation-free), falling back to clarabel when it finds no interior
    /// point or fails; other contact counts: clarabel.
    Barrier,
    /// clarabel (interior point, conic) always.
    Clarabel,
}

/// Limits of the grasp-force second-order-cone program.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GraspForceConfig {
    /// Minimum normal force at every contact (N) when the grip is full.
    pub min_normal_force: f64,
    /// Fraction of each joint's URDF effort the grasp forces may use
    /// (`|J_iᵀ f_i| ≤ fraction · τ_max`); the rest is left to the impedance
    /// terms.
    pub torque_fraction: f64,
    /// Rebuild the clarabel problem on every solve instead of updating its
    /// data in place (slower; for comparison).
    pub rebuild_each_solve: bool,
    /// Solver iteration limit.
    pub max_iterations: u32,
    /// The solver.
    pub method: GraspForceMethod,
    /// Duality-gap and feasibility tolerance of the solve (absolute and
    /// relative; forces in N): 1e-6 N is far below what a fingertip can
    /// resolve, and takes about 6 interior-point iterations.
    pub tolerance: f64,
}

impl Default for GraspForceConfig {
    fn default() -> Self {
        Self {
            min_normal_force: 0.5,
            torque_fraction: 0.5,
            rebuild_each_solve: false,
            max_iterations: 50,
            method: GraspForceMethod::Barrier,
            tolerance: 1e-6,
        }
    }
}

impl GraspForceConfig {
    pub(crate) fn validate(&self) -> crate::Result<()> {
        let ok = self.min_normal_force.is_finite()
            && self.min_normal_force >= 0.0
            && self.torque_fraction > 0.0
            && self.torque_fraction <= 1.0
            && self.max_iterations > 0
            && self.tolerance.is_finite()
            && self.tolerance > 0.0
            && self.tolerance < 1e-2;
        if ok { Ok(()) } else { Err(crate::ControllerError::InvalidConfig(format!("grasp force: {self:?}"))) }
    }
}
