//! Pseudo-inverses and damped least squares.
//!
//! nalgebra, not faer: every matrix telehand inverts is small (at most
//! 12 x 16 for four fingertips, 6 x 12 for an object Jacobian), where
//! faer's blocked, parallel kernels bring nothing and nalgebra's static
//! 3-vectors and 3x3 matrices are what the spatial algebra already uses, so
//! one library serves both. The SVD-based functions allocate (setup and
//! 20 Hz paths); [`DampedLeastSquares`] solves in preallocated memory for
//! the faster loops.

use nalgebra::{DMatrix, DMatrixView, DVector};

use crate::algorithms::{cholesky_in_place, cholesky_solve_in_place};
use crate::error::{Result, check_len};

/// The Moore-Penrose pseudo-inverse by SVD. Singular values below
/// `rcond · σ_max` count as zero (the rank threshold), so a rank-deficient
/// matrix gives the minimum-norm solution and never blows up.
pub fn pseudo_inverse(a: &DMatrix<f64>, rcond: f64) -> DMatrix<f64> {
    let svd = a.clone().svd(true, true);
    let smax = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let tol = rcond * smax;
    let u = svd.u.as_ref().expect("requested");
    let vt = svd.v_t.as_ref().expect("requested");
    let mut out = DMatrix::zeros(a.ncols(), a.nrows());
    for (k, &s) in svd.singular_values.iter().enumerate() {
        if s > tol && s > 0.0 {
            out += vt.row(k).transpose() * u.column(k).transpose() / s;
        }
    }
    out
}

/// The damped pseudo-inverse `V diag(σ / (σ² + λ²)) Uᵀ` (Nakamura and
/// Hanafusa 1986; Wampler 1986). Its norm is at most `1 / (2λ)` however
/// singular `a` is.
pub fn damped_pseudo_inverse(a: &DMatrix<f64>, lambda: f64) -> DMatrix<f64> {
    let svd = a.clone().svd(true, true);
    let u = svd.u.as_ref().expect("requested");
    let vt = svd.v_t.as_ref().expect("requested");
    let l2 = lambda * lambda;
    let mut out = DMatrix::zeros(a.ncols(), a.nrows());
    for (k, &s) in svd.singular_values.iter().enumerate() {
        let g = if s * s + l2 > 0.0 { s / (s * s + l2) } else { 0.0 };
        out += vt.row(k).transpose() * u.column(k).transpose() * g;
    }
    out
}

/// The singular values of `a`, largest first.
pub fn singular_values(a: &DMatrix<f64>) -> DVector<f64> {
    let mut s = a.clone().singular_values();
    s.as_mut_slice().sort_by(|x, y| y.total_cmp(x));
    s
}

/// Damped least squares `x = argmin |A x − b|² + λ² |x|²` for an m x n
/// matrix, solved through the smaller of `A Aᵀ + λ² I` and `Aᵀ A + λ² I`
/// by Cholesky in memory allocated once.
#[derive(Clone, Debug)]
pub struct DampedLeastSquares {
    rows: usize,
    cols: usize,
    gram: DMatrix<f64>,
    rhs: DVector<f64>,
}

impl DampedLeastSquares {
    /// A solver for m x n matrices.
    pub fn new(rows: usize, cols: usize) -> Self {
        let k = rows.min(cols);
        Self { rows, cols, gram: DMatrix::zeros(k, k), rhs: DVector::zeros(k) }
    }

    /// Solves for `x` (length n) given `a` (m x n) and `b` (length m). With
    /// `lambda == 0` this is the plain least-squares / minimum-norm solution
    /// and fails on a rank-deficient `a`.
    pub fn solve(&mut self, a: DMatrixView<'_, f64>, b: &[f64], lambda: f64, x: &mut [f64]) -> Result<()> {
        check_len("rows of A", self.rows, a.nrows())?;
        check_len("columns of A", self.cols, a.ncols())?;
        check_len("b", self.rows, b.len())?;
        check_len("x", self.cols, x.len())?;
        let l2 = lambda * lambda;
        if self.rows <= self.cols {
            // x = Aᵀ (A Aᵀ + λ² I)⁻¹ b
            for (i, &bi) in b.iter().enumerate() {
                for k in 0..=i {
                    let g = a.row(i).dot(&a.row(k));
                    self.gram[(i, k)] = g;
                    self.gram[(k, i)] = g;
                }
                self.gram[(i, i)] += l2;
                self.rhs[i] = bi;
            }
            cholesky_in_place(&mut self.gram, "A Aᵀ + λ² I")?;
            cholesky_solve_in_place(&self.gram, &mut self.rhs);
            for (j, xj) in x.iter_mut().enumerate() {
                *xj = a.column(j).dot(&self.rhs);
            }
        } else {
            // x = (Aᵀ A + λ² I)⁻¹ Aᵀ b
            a.tr_mul_to(&a, &mut self.gram);
            for j in 0..self.cols {
                self.gram[(j, j)] += l2;
                let mut s = 0.0;
                for i in 0..self.rows {
                    s += a[(i, j)] * b[i];
                }
                self.rhs[j] = s;
            }
            cholesky_in_place(&mut self.gram, "Aᵀ A + λ² I")?;
            cholesky_solve_in_place(&self.gram, &mut self.rhs);
            x.copy_from_slice(self.rhs.as_slice());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pseudo_inverse_satisfies_penrose_conditions() {
        let a = DMatrix::from_row_slice(3, 4, &[1.0, 2.0, 0.0, -1.0, 0.5, 0.1, 3.0, 0.0, 1.5, 2.1, 3.0, -1.0]);
        // Row 3 = row 1 + row 2: rank 2.
        let p = pseudo_inverse(&a, 1e-10);
        assert!((&a * &p * &a - &a).norm() < 1e-10);
        assert!((&p * &a * &p - &p).norm() < 1e-10);
        assert!(((&a * &p).transpose() - &a * &p).norm() < 1e-10);
        assert!(((&p * &a).transpose() - &p * &a).norm() < 1e-10);
    }

    #[test]
    fn damped_pseudo_inverse_is_bounded_at_a_singularity() {
        for eps in [1e-2, 1e-6, 1e-12, 0.0] {
            let a = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 1.0, eps, 0.0]);
            let lambda = 0.05;
            let p = damped_pseudo_inverse(&a, lambda);
            let norm = singular_values(&p)[0];
            assert!(norm <= 1.0 / (2.0 * lambda) + 1e-9, "eps {eps}: {norm}");
        }
    }

    #[test]
    fn damped_least_squares_matches_damped_pseudo_inverse() {
        for (m, n) in [(3, 5), (5, 3), (4, 4)] {
            let a = DMatrix::from_fn(m, n, |i, j| ((i * 7 + j * 3) as f64 * 0.37).sin());
            let b: Vec<f64> = (0..m).map(|i| (i as f64 * 1.3).cos()).collect();
            let mut x = vec![0.0; n];
            let mut dls = DampedLeastSquares::new(m, n);
            dls.solve(a.as_view(), &b, 0.1, &mut x).unwrap();
            let expected = damped_pseudo_inverse(&a, 0.1) * DVector::from_column_slice(&b);
            assert!((DVector::from_column_slice(&x) - expected).norm() < 1e-10, "{m}x{n}");
        }
    }
}
