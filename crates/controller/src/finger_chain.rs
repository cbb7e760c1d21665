//! One finger's place in the model.

use nalgebra::{DMatrix, Matrix3, Matrix3x4, Vector3};
use telehand_kinematics::spatial::skew;
use telehand_kinematics::{Data, FrameId, Model, ReferenceFrame, frame_chain_jacobian};

use crate::error::{ControllerError, Result};
use crate::finger::Finger;

/// Where one finger lives in a [`Model`]: its tip frame, the `v` indices of
/// its four joints (root first) and their limits.
#[derive(Clone, Debug)]
pub struct FingerChain {
    /// Which finger.
    pub finger: Finger,
    /// The tip frame (fingertip sphere centre).
    pub tip: FrameId,
    /// `v` indices of the chain's joints, root first.
    pub idx: [usize; 4],
    /// Effort limits (N·m) of those joints.
    pub effort: [f64; 4],
    /// Lower position limits (rad).
    pub lower: [f64; 4],
    /// Upper position limits (rad).
    pub upper: [f64; 4],
    /// Velocity limits (rad/s).
    pub velocity: [f64; 4],
}

impl FingerChain {
    /// Looks the finger up in `model` (its tip frame must be moved by exactly
    /// four joints).
    pub fn new(model: &Model, finger: Finger) -> Result<Self> {
        let tip = model.frame_id(finger.tip_frame())?;
        let support = model.frame_support(tip);
        if support.len() != 4 {
            return Err(ControllerError::Grasp(format!(
                "{}: expected a 4-joint chain, found {} joints",
                finger.tip_frame(),
                support.len()
            )));
        }
        let mut c =
            Self { finger, tip, idx: [0; 4], effort: [0.0; 4], lower: [0.0; 4], upper: [0.0; 4], velocity: [0.0; 4] };
        for (k, &j) in support.iter().enumerate() {
            let joint = &model.joints[j];
            c.idx[k] = joint.idx_v;
            c.effort[k] = joint.limits.effort;
            c.lower[k] = joint.limits.lower;
            c.upper[k] = joint.limits.upper;
            c.velocity[k] = joint.limits.velocity;
        }
        Ok(c)
    }

    /// The tip position in the world from the last frame placements.
    #[inline]
    pub fn tip_position(&self, data: &Data) -> Vector3<f64> {
        data.omf[self.tip].translation
    }

    /// The 3 x 4 positional Jacobian of the tip (LOCAL_WORLD_ALIGNED linear
    /// rows) from the last frame placements; `buf` is a 6 x 4 workspace.
    #[inline]
    pub fn tip_jacobian(&self, model: &Model, data: &Data, buf: &mut DMatrix<f64>) -> Result<Matrix3x4<f64>> {
        frame_chain_jacobian(model, data, self.tip, ReferenceFrame::LocalWorldAligned, buf.as_view_mut())?;
        Ok(buf.fixed_view::<3, 4>(0, 0).into_owned())
    }

    /// The 3 x 4 positional Jacobian of the finger-fixed point at `point`
    /// (world) on the tip's link: `J_v − [point − p_tip]× J_ω`, from the
    /// last frame placements; `buf` is a 6 x 4 workspace.
    #[inline]
    pub fn point_jacobian(
        &self,
        model: &Model,
        data: &Data,
        point: &Vector3<f64>,
        buf: &mut DMatrix<f64>,
    ) -> Result<Matrix3x4<f64>> {
        frame_chain_jacobian(model, data, self.tip, ReferenceFrame::LocalWorldAligned, buf.as_view_mut())?;
        let j_v: Matrix3x4<f64> = buf.fixed_view::<3, 4>(0, 0).into_owned();
        let j_w: Matrix3x4<f64> = buf.fixed_view::<3, 4>(3, 0).into_owned();
        Ok(j_v - skew(&(point - self.tip_position(data))) * j_w)
    }
}

/// The adaptive damping `λ² = λ_max² (1 − (σ_min/ε)²)` for `σ_min < ε`, else
/// 0 (Nakamura and Hanafusa 1986; Chiaverini 1997), for a 3 x 4 Jacobian,
/// with `σ_min` from the 3 x 3 Gram matrix `J Jᵀ` (stack only). Returns
/// `(λ², σ_min)`.
#[inline]
pub(crate) fn adaptive_damping(j: &Matrix3x4<f64>, lambda_max: f64, epsilon: f64) -> (f64, f64) {
    let gram: Matrix3<f64> = j * j.transpose();
    let eig = gram.symmetric_eigenvalues();
    let smin = eig.min().max(0.0).sqrt();
    let l2 = if smin < epsilon {
        let r = smin / epsilon;
        lambda_max * lambda_max * (1.0 - r * r)
    } else {
        0.0
    };
    (l2, smin)
}

/// `q̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ v` for a 3 x 4 Jacobian (the damped
/// pseudo-inverse applied to `v`); a tiny floor keeps the solve defined at
/// an exact singularity.
#[inline]
pub(crate) fn damped_solve(j: &Matrix3x4<f64>, v: &Vector3<f64>, lambda2: f64) -> nalgebra::Vector4<f64> {
    let mut gram: Matrix3<f64> = j * j.transpose();
    let floor = 1e-12;
    for k in 0..3 {
        gram[(k, k)] += lambda2 + floor;
    }
    match gram.cholesky() {
        Some(ch) => j.transpose() * ch.solve(v),
        None => nalgebra::Vector4::zeros(),
    }
}
