//! Composite rigid-body algorithm: the joint-space mass matrix.

use nalgebra::DMatrix;

use crate::algorithms::forward_kinematics;
use crate::data::Data;
use crate::error::Result;
use crate::model::Model;

/// The joint-space mass matrix `M(q)` (both triangles filled), also left in
/// `data.m`.
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>> {
    forward_kinematics(model, data, q)?;
    let n = model.njoints();
    data.ycrb[1..n].copy_from_slice(&model.inertias[1..n]);
    for i in (1..n).rev() {
        let parent = model.joints[i].parent;
        if parent > 0 {
            let y = data.limi[i].act_inertia(&data.ycrb[i]);
            data.ycrb[parent] += y;
        }
    }
    for i in 1..n {
        let ji = &model.joints[i];
        // F = Ycrb_i S_i, carried up the support and projected on each axis.
        let mut force = data.ycrb[i].mul_motion(&ji.motion_subspace());
        let ci = ji.idx_v;
        data.m[(ci, ci)] = ji.motion_subspace().dot(&force);
        let mut j = i;
        while model.joints[j].parent > 0 {
            force = data.limi[j].act_force(&force);
            j = model.joints[j].parent;
            let cj = model.joints[j].idx_v;
            let mij = model.joints[j].motion_subspace().dot(&force);
            data.m[(ci, cj)] = mij;
            data.m[(cj, ci)] = mij;
        }
    }
    // Entries of joints on different branches are zero; they were never
    // written after Data::new (all zero) and stay so.
    Ok(&data.m)
}
