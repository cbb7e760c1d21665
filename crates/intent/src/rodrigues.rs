//! Rotation vectors and matrices.

use nalgebra::{Matrix3, Vector3};
use telehand_kinematics::spatial::skew;

/// The goal rotation from the integrated angles θ by Rodrigues' formula,
/// `R = I + E sin θ + E² (1 − cos θ)` with `θ = ‖θ‖` and `E` the skew
/// matrix of the UNIT axis `θ / θ` (the paper prints `E` with the raw
/// components of θ; Rodrigues' formula needs the unit axis). Below
/// 1e-8 rad the first-order form `I + [θ]` is used.
pub fn rodrigues(theta: &Vector3<f64>) -> Matrix3<f64> {
    let a = theta.norm();
    if a < 1e-8 {
        return Matrix3::identity() + skew(theta);
    }
    let e = skew(&(theta / a));
    Matrix3::identity() + e * a.sin() + e * e * (1.0 - a.cos())
}

/// The rotation vector of a rotation matrix (the SO(3) logarithm), angle
/// in [0, π].
pub fn rotation_vector(r: &Matrix3<f64>) -> Vector3<f64> {
    telehand_kinematics::spatial::log_so3(r)
}

/// `(x, y, z, w)` unit quaternion of a rotation matrix.
pub fn quaternion_xyzw(r: &Matrix3<f64>) -> [f64; 4] {
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(*r));
    [q.i, q.j, q.k, q.w]
}
