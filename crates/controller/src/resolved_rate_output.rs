//! What one resolved-rate step produces.

use nalgebra::Vector3;

/// The output of [`crate::ResolvedRate::step`].
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedRateOutput {
    /// The new desired joint positions (model `q` order), within limits.
    pub q_des: Vec<f64>,
    /// The commanded joint rates `(q_des_new − q_des_old) / Δt`, within the
    /// velocity limits.
    pub qd_des: Vec<f64>,
    /// `log(Rᵀ R_o)`: the orientation error in the object's body frame (rad).
    pub orientation_error_body: Vector3<f64>,
    /// The same in world (palm) axes: `R log(Rᵀ R_o)`.
    pub orientation_error_world: Vector3<f64>,
    /// Goal position minus object position (m, world).
    pub position_error: Vector3<f64>,
    /// The commanded object twist `[v; ω]` (world axes, at the object centre).
    pub object_twist: [f64; 6],
    /// The smallest fingertip-Jacobian singular value over the touching
    /// fingers (m).
    pub min_singular_value: f64,
    /// The share of the commanded object rotation the object realises, per
    /// world axis, as [`crate::ResolvedRateConfig::slip_compensation_s`]
    /// measures it (1 where not measured, or off); the command was divided
    /// by it.
    pub realised_share: Vector3<f64>,
    /// Whether a velocity or position limit cut the command.
    pub limited: bool,
    /// The first joint (`v` index) whose position limit stopped the step.
    pub limiting_joint: Option<usize>,
}

impl ResolvedRateOutput {
    pub(crate) fn new(nv: usize) -> Self {
        Self {
            q_des: vec![0.0; nv],
            qd_des: vec![0.0; nv],
            orientation_error_body: Vector3::zeros(),
            orientation_error_world: Vector3::zeros(),
            position_error: Vector3::zeros(),
            object_twist: [0.0; 6],
            min_singular_value: 0.0,
            realised_share: Vector3::repeat(1.0),
            limited: false,
            limiting_joint: None,
        }
    }
}
