//! SO(3): the rotation group. Exponential and logarithm maps that stay
//! accurate at the identity and near a half turn.

use nalgebra::{Matrix3, Vector3};

/// Below this angle (rad) the maps switch to Taylor series.
const SMALL_ANGLE: f64 = 1e-6;

/// The skew-symmetric matrix `[w]×` with `[w]× v = w × v`.
#[inline]
pub fn skew(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0)
}

/// The vector of a skew-symmetric matrix (the inverse of [`skew`]); for a
/// general matrix, the vector of its skew-symmetric part.
#[inline]
pub fn unskew(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]) * 0.5
}

/// The exponential map: the rotation by `|w|` about `w / |w|` (Rodrigues).
pub fn exp_so3(w: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = w.norm_squared();
    let theta = theta2.sqrt();
    // a = sin θ / θ, b = (1 - cos θ) / θ²
    let (a, b) = if theta < SMALL_ANGLE {
        (1.0 - theta2 / 6.0, 0.5 - theta2 / 24.0)
    } else {
        (theta.sin() / theta, (1.0 - theta.cos()) / theta2)
    };
    let k = skew(w);
    Matrix3::identity() + k * a + k * k * b
}

/// The logarithm map: the rotation vector `θ a` (θ in [0, π]) of a rotation
/// matrix.
///
/// Accurate at the identity (Taylor series) and near θ = π, where the usual
/// formula `θ / (2 sin θ) (R − Rᵀ)` divides by almost zero: there the axis
/// comes from the symmetric part `(R + Rᵀ)/2 = cos θ I + (1 − cos θ) a aᵀ`
/// and its sign from the skew part.
pub fn log_so3(r: &Matrix3<f64>) -> Vector3<f64> {
    let cos = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let s = unskew(r); // = sin θ · a
    let sin = s.norm();
    let theta = sin.atan2(cos);
    if theta < SMALL_ANGLE {
        // θ / sin θ ≈ 1 + θ²/6
        return s * (1.0 + theta * theta / 6.0);
    }
    if cos > -0.5 {
        return s * (theta / sin);
    }
    // Near π: read the axis from the symmetric part, taking the largest
    // diagonal entry as the pivot for accuracy.
    let one_minus_cos = 1.0 - cos;
    let d = r.diagonal();
    let i = if d.x >= d.y && d.x >= d.z {
        0
    } else if d.y >= d.z {
        1
    } else {
        2
    };
    let ai = ((r[(i, i)] - cos) / one_minus_cos).max(0.0).sqrt();
    let mut axis = Vector3::zeros();
    axis[i] = ai;
    for j in 0..3 {
        if j != i {
            axis[j] = (r[(i, j)] + r[(j, i)]) * 0.5 / (one_minus_cos * ai);
        }
    }
    axis.normalize_mut();
    if axis.dot(&s) < 0.0 {
        axis = -axis;
    }
    axis * theta
}

/// The right Jacobian's inverse is not needed in telehand; the left Jacobian
/// of SO(3), `J(w)`, maps a rotation-vector rate to the body angular
/// velocity expressed in the fixed frame: `ω = J(w) ẇ`.
pub fn left_jacobian_so3(w: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = w.norm_squared();
    let theta = theta2.sqrt();
    // b = (1 - cos θ)/θ², c = (θ - sin θ)/θ³
    let (b, c) = if theta < 1e-4 {
        (0.5 - theta2 / 24.0, 1.0 / 6.0 - theta2 / 120.0)
    } else {
        ((1.0 - theta.cos()) / theta2, (theta - theta.sin()) / (theta2 * theta))
    };
    let k = skew(w);
    Matrix3::identity() + k * b + k * k * c
}

/// The inverse of [`left_jacobian_so3`].
pub fn left_jacobian_inv_so3(w: &Vector3<f64>) -> Matrix3<f64> {
    let theta2 = w.norm_squared();
    let theta = theta2.sqrt();
    // e = 1/θ² − (1 + cos θ)/(2 θ sin θ)
    let e = if theta < 1e-4 {
        1.0 / 12.0 + theta2 / 720.0
    } else {
        1.0 / theta2 - (1.0 + theta.cos()) / (2.0 * theta * theta.sin())
    };
    let k = skew(w);
    Matrix3::identity() - k * 0.5 + k * k * e
}

/// The rotation of URDF roll-pitch-yaw angles: `Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy_to_matrix(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_close(a: &Matrix3<f64>, b: &Matrix3<f64>, tol: f64) {
        assert!((a - b).abs().max() < tol, "{a} vs {b}");
    }

    #[test]
    fn exp_log_round_trip_near_zero_and_pi() {
        let axes = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, -1.0, 0.0),
            Vector3::new(0.3, -0.5, 0.8).normalize(),
            Vector3::new(-0.7, 0.1, -0.2).normalize(),
        ];
        let angles = [
            0.0,
            1e-12,
            1e-7,
            1e-3,
            0.5,
            2.0,
            3.0,
            std::f64::consts::PI - 1e-3,
            std::f64::consts::PI - 1e-7,
            std::f64::consts::PI - 1e-10,
        ];
        for a in &axes {
            for &t in &angles {
                let w = a * t;
                let r = exp_so3(&w);
                let w2 = log_so3(&r);
                assert!((w - w2).norm() < 1e-8, "axis {a} angle {t}: {w2}");
                assert_close(&exp_so3(&w2), &r, 1e-12);
                // orthonormal
                assert_close(&(r.transpose() * r), &Matrix3::identity(), 1e-12);
            }
        }
    }

    #[test]
    fn log_at_exact_half_turn_gives_angle_pi() {
        let r = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
        let w = log_so3(&r);
        assert!((w.norm() - std::f64::consts::PI).abs() < 1e-12);
        assert!((w.normalize().x.abs() - 1.0).abs() < 1e-12);
        assert_close(&exp_so3(&w), &r, 1e-12);
    }

    #[test]
    fn left_jacobian_matches_finite_difference_and_inverse() {
        let w = Vector3::new(0.4, -1.1, 0.7);
        let j = left_jacobian_so3(&w);
        assert_close(&(j * left_jacobian_inv_so3(&w)), &Matrix3::identity(), 1e-12);
        // exp(w + dw) ≈ exp(J dw) exp(w)
        let h = 1e-7;
        for k in 0..3 {
            let mut dw = Vector3::zeros();
            dw[k] = h;
            let lhs = exp_so3(&(w + dw)) * exp_so3(&w).transpose();
            let omega = log_so3(&lhs) / h;
            assert!((omega - j.column(k)).norm() < 1e-6);
        }
    }

    #[test]
    fn rpy_matches_composition() {
        let r = rpy_to_matrix(0.1, -0.4, 1.3);
        let rx = exp_so3(&Vector3::new(0.1, 0.0, 0.0));
        let ry = exp_so3(&Vector3::new(0.0, -0.4, 0.0));
        let rz = exp_so3(&Vector3::new(0.0, 0.0, 1.3));
        assert_close(&r, &(rz * ry * rx), 1e-14);
    }
}
