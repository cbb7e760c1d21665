//! Forward dynamics by Cholesky factorisation of the mass matrix.

use nalgebra::{DMatrix, DVector};

use crate::algorithms::{crba, nonlinear_effects};
use crate::data::Data;
use crate::error::{KinematicsError, Result, check_len};
use crate::model::Model;

/// The joint accelerations `q̈ = M(q)⁻¹ (τ − C(q, v) v − g(q))`, also left
/// in `data.ddq`; the Cholesky factor of `M` is left in `data.m_chol`.
///
/// O(n³) in the number of joints, which for a 16-joint hand with 4-deep
/// chains costs about what the O(n) articulated-body algorithm does.
pub fn forward_dynamics<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Result<&'d DVector<f64>> {
    check_len("tau", model.nv, tau.len())?;
    nonlinear_effects(model, data, q, v)?;
    crba(model, data, q)?;
    for ((ddq, t), n) in data.ddq.iter_mut().zip(tau).zip(data.nle.iter()) {
        *ddq = t - n;
    }
    data.m_chol.copy_from(&data.m);
    cholesky_in_place(&mut data.m_chol, "the mass matrix")?;
    cholesky_solve_in_place(&data.m_chol, &mut data.ddq);
    Ok(&data.ddq)
}

/// Factorises a symmetric positive-definite matrix as `L Lᵀ` in place (the
/// lower triangle receives L; the strict upper triangle is zeroed).
///
/// Written here rather than taken from nalgebra because nalgebra's
/// `Cholesky::new` consumes its matrix, so a failed factorisation would
/// lose the preallocated workspace.
pub fn cholesky_in_place(a: &mut DMatrix<f64>, what: &'static str) -> Result<()> {
    let n = a.nrows();
    check_len("matrix columns", n, a.ncols())?;
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        // Written so that a NaN pivot fails too.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(d > 0.0) {
            return Err(KinematicsError::NotPositiveDefinite { what, pivot: j, value: d });
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in (j + 1)..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
        for i in 0..j {
            a[(i, j)] = 0.0;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = b` in place, given the factor from [`cholesky_in_place`].
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, b: &mut DVector<f64>) {
    let n = l.nrows();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}
