//! Least-squares rigid fit of point sets (Kabsch / Horn).

use nalgebra::{Matrix3, Vector3};
use telehand_kinematics::spatial::Se3;

/// The rigid transform `T` minimising `Σ |T a_i − b_i|²` (Kabsch 1976,
/// Horn 1987): SVD of the 3 x 3 cross-covariance, with the reflection
/// case corrected. Needs at least three non-collinear points;
/// allocation-free.
pub fn rigid_fit(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> Se3 {
    let n = a.len().min(b.len());
    if n == 0 {
        return Se3::IDENTITY;
    }
    let inv = 1.0 / n as f64;
    let ca: Vector3<f64> = a[..n].iter().sum::<Vector3<f64>>() * inv;
    let cb: Vector3<f64> = b[..n].iter().sum::<Vector3<f64>>() * inv;
    let mut h = Matrix3::zeros();
    for i in 0..n {
        h += (a[i] - ca) * (b[i] - cb).transpose();
    }
    let svd = h.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return Se3::from_translation(cb - ca);
    };
    let v = vt.transpose();
    let d = (v * u.transpose()).determinant();
    let mut s = Matrix3::identity();
    if d < 0.0 {
        s[(2, 2)] = -1.0;
    }
    let r = v * s * u.transpose();
    Se3::new(r, cb - r * ca)
}
