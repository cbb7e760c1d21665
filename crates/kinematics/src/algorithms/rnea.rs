//! Recursive Newton-Euler: inverse dynamics and its special cases.

use nalgebra::{DVector, Vector3};

use crate::data::Data;
use crate::error::{Result, check_len};
use crate::model::Model;
use crate::spatial::Motion;

/// Which buffer of [`Data`] receives the torques.
#[derive(Clone, Copy)]
enum Output {
    Tau,
    Nle,
    Gravity,
    Coriolis,
}

/// The joint torques `τ = M(q) a + C(q, v) v + g(q)` that produce
/// acceleration `a` at `(q, v)` (recursive Newton-Euler). The result is
/// also left in `data.tau`.
pub fn rnea<'d>(model: &Model, data: &'d mut Data, q: &[f64], v: &[f64], a: &[f64]) -> Result<&'d DVector<f64>> {
    check_len("v", model.nv, v.len())?;
    check_len("a", model.nv, a.len())?;
    run(model, data, q, Some(v), Some(a), true, Output::Tau)?;
    Ok(&data.tau)
}

/// The generalised gravity `g(q)` (RNEA with v = a = 0), also left in
/// `data.g`.
pub fn compute_generalized_gravity<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DVector<f64>> {
    run(model, data, q, None, None, true, Output::Gravity)?;
    Ok(&data.g)
}

/// The non-linear effects `C(q, v) v + g(q)` (RNEA with a = 0), also left
/// in `data.nle`.
pub fn nonlinear_effects<'d>(model: &Model, data: &'d mut Data, q: &[f64], v: &[f64]) -> Result<&'d DVector<f64>> {
    check_len("v", model.nv, v.len())?;
    run(model, data, q, Some(v), None, true, Output::Nle)?;
    Ok(&data.nle)
}

/// The Coriolis and centrifugal torques `C(q, v) v` (RNEA with a = 0 and
/// no gravity), also left in `data.coriolis`.
pub fn coriolis_torque<'d>(model: &Model, data: &'d mut Data, q: &[f64], v: &[f64]) -> Result<&'d DVector<f64>> {
    check_len("v", model.nv, v.len())?;
    run(model, data, q, Some(v), None, false, Output::Coriolis)?;
    Ok(&data.coriolis)
}

fn run(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: Option<&[f64]>,
    a: Option<&[f64]>,
    gravity: bool,
    out: Output,
) -> Result<()> {
    check_len("q", model.nq, q.len())?;
    // Gravity enters as a base acceleration of −g.
    let a0 = if gravity { -model.gravity } else { Vector3::zeros() };
    data.v[0] = Motion::ZERO;
    data.a[0] = Motion::new(a0, Vector3::zeros());
    for i in 1..model.njoints() {
        let joint = &model.joints[i];
        let k = joint.idx_v;
        let limi = joint.placement * joint.transform(q[k]);
        data.limi[i] = limi;
        data.omi[i] = data.omi[joint.parent] * limi;
        let s = joint.motion_subspace();
        let qd = v.map_or(0.0, |v| v[k]);
        let qdd = a.map_or(0.0, |a| a[k]);
        let vj = s * qd;
        let vi = limi.act_inv_motion(&data.v[joint.parent]) + vj;
        let ai = limi.act_inv_motion(&data.a[joint.parent]) + s * qdd + vi.cross(&vj);
        data.v[i] = vi;
        data.a[i] = ai;
        let y = &model.inertias[i];
        data.f[i] = y.mul_motion(&ai) + vi.cross_force(&y.mul_motion(&vi));
    }
    let tau = match out {
        Output::Tau => &mut data.tau,
        Output::Nle => &mut data.nle,
        Output::Gravity => &mut data.g,
        Output::Coriolis => &mut data.coriolis,
    };
    for i in (1..model.njoints()).rev() {
        let joint = &model.joints[i];
        tau[joint.idx_v] = joint.motion_subspace().dot(&data.f[i]);
        let parent = joint.parent;
        if parent > 0 {
            let fp = data.limi[i].act_force(&data.f[i]);
            data.f[parent] += fp;
        }
    }
    Ok(())
}
