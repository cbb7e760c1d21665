//! The preallocated workspace of the algorithms.

use nalgebra::{DMatrix, DVector};

use crate::model::Model;
use crate::spatial::{Force, Inertia, Motion, Se3};

/// Everything the algorithms compute, allocated once for a [`Model`], in the
/// manner of Pinocchio's `Data`. After [`Data::new`] no algorithm of this
/// crate allocates.
#[derive(Clone, Debug)]
pub struct Data {
    /// Joint placements in the world (`oMi`).
    pub omi: Vec<Se3>,
    /// Joint placements in their parent joint's frame (`liMi`).
    pub limi: Vec<Se3>,
    /// Frame placements in the world (`oMf`).
    pub omf: Vec<Se3>,
    /// Joint spatial velocities, in the joint frames.
    pub v: Vec<Motion>,
    /// Joint spatial accelerations, in the joint frames.
    pub a: Vec<Motion>,
    /// Joint spatial forces, in the joint frames.
    pub f: Vec<Force>,
    /// Composite rigid-body inertias (CRBA).
    pub ycrb: Vec<Inertia>,
    /// Joint torques from [`crate::rnea`].
    pub tau: DVector<f64>,
    /// Non-linear effects `C(q, v) v + g(q)`.
    pub nle: DVector<f64>,
    /// Generalised gravity `g(q)`.
    pub g: DVector<f64>,
    /// Coriolis and centrifugal torques `C(q, v) v`.
    pub coriolis: DVector<f64>,
    /// Joint-space mass matrix `M(q)` (both triangles filled).
    pub m: DMatrix<f64>,
    /// Joint accelerations from [`crate::forward_dynamics`].
    pub ddq: DVector<f64>,
    /// Cholesky factor `L` of `M` (lower triangle) from the last forward
    /// dynamics call.
    pub m_chol: DMatrix<f64>,
}

impl Data {
    /// A workspace sized for `model`.
    pub fn new(model: &Model) -> Self {
        let nj = model.njoints();
        let nv = model.nv;
        Self {
            omi: vec![Se3::IDENTITY; nj],
            limi: vec![Se3::IDENTITY; nj],
            omf: vec![Se3::IDENTITY; model.frames.len()],
            v: vec![Motion::ZERO; nj],
            a: vec![Motion::ZERO; nj],
            f: vec![Force::ZERO; nj],
            ycrb: vec![Inertia::ZERO; nj],
            tau: DVector::zeros(nv),
            nle: DVector::zeros(nv),
            g: DVector::zeros(nv),
            coriolis: DVector::zeros(nv),
            m: DMatrix::zeros(nv, nv),
            ddq: DVector::zeros(nv),
            m_chol: DMatrix::zeros(nv, nv),
        }
    }
}
