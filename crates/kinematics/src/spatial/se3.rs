//! SE(3): rigid transforms, their action on spatial vectors, exp and log.

use nalgebra::{Matrix3, Matrix4, Matrix6, Vector3};
use std::ops::Mul;

use super::so3::{exp_so3, left_jacobian_inv_so3, left_jacobian_so3, log_so3, rpy_to_matrix, skew};
use super::{Force, Inertia, Motion};

/// A rigid transform `aMb`: the pose of frame b in frame a, mapping
/// coordinates in b to coordinates in a as `x_a = R x_b + p`.
///
/// The rotation is kept as a matrix (not a quaternion): the spatial
/// algorithms apply it far more often than they compose it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3 {
    /// Rotation `R`.
    pub rotation: Matrix3<f64>,
    /// Translation `p`.
    pub translation: Vector3<f64>,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Se3 {
    /// The identity.
    pub const IDENTITY: Self = Self {
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        translation: Vector3::new(0.0, 0.0, 0.0),
    };

    /// From rotation and translation.
    #[inline]
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self { rotation, translation }
    }

    /// A pure translation.
    #[inline]
    pub fn from_translation(translation: Vector3<f64>) -> Self {
        Self { rotation: Matrix3::identity(), translation }
    }

    /// A pure rotation.
    #[inline]
    pub fn from_rotation(rotation: Matrix3<f64>) -> Self {
        Self { rotation, translation: Vector3::zeros() }
    }

    /// From a URDF `<origin xyz rpy>`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Self { rotation: rpy_to_matrix(rpy[0], rpy[1], rpy[2]), translation: Vector3::from(xyz) }
    }

    /// The inverse transform `bMa`.
    #[inline]
    pub fn inverse(&self) -> Self {
        let rt = self.rotation.transpose();
        Self { rotation: rt, translation: -(rt * self.translation) }
    }

    /// Maps a point from b to a.
    #[inline]
    pub fn transform_point(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * x + self.translation
    }

    /// Expresses in a a twist given in b.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let angular = self.rotation * m.angular;
        Motion { linear: self.rotation * m.linear + self.translation.cross(&angular), angular }
    }

    /// Expresses in b a twist given in a.
    #[inline]
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        let rt = self.rotation.transpose();
        Motion { linear: rt * (m.linear - self.translation.cross(&m.angular)), angular: rt * m.angular }
    }

    /// Expresses in a a wrench given in b.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let linear = self.rotation * f.linear;
        Force { linear, angular: self.rotation * f.angular + self.translation.cross(&linear) }
    }

    /// Expresses in b a wrench given in a.
    #[inline]
    pub fn act_inv_force(&self, f: &Force) -> Force {
        let rt = self.rotation.transpose();
        Force { linear: rt * f.linear, angular: rt * (f.angular - self.translation.cross(&f.linear)) }
    }

    /// Expresses in a an inertia given about b's origin in b's axes.
    pub fn act_inertia(&self, y: &Inertia) -> Inertia {
        let r = &self.rotation;
        let p = &self.translation;
        let h = r * y.first_moment;
        let rot = r * y.rotational * r.transpose();
        // Σ m (|y+p|² E − (y+p)(y+p)ᵀ) expanded about the new origin.
        let cross_terms = Matrix3::identity() * (2.0 * p.dot(&h)) - (h * p.transpose() + p * h.transpose());
        let shift = (Matrix3::identity() * p.norm_squared() - p * p.transpose()) * y.mass;
        Inertia { mass: y.mass, first_moment: h + p * y.mass, rotational: rot + cross_terms + shift }
    }

    /// The 6x6 adjoint matrix: `Ad · [v; ω]_b = [v; ω]_a`.
    pub fn adjoint(&self) -> Matrix6<f64> {
        let mut ad = Matrix6::zeros();
        let r = &self.rotation;
        ad.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
        ad.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
        ad.fixed_view_mut::<3, 3>(0, 3).copy_from(&(skew(&self.translation) * r));
        ad
    }

    /// The 4x4 homogeneous matrix.
    pub fn to_homogeneous(&self) -> Matrix4<f64> {
        let mut h = Matrix4::identity();
        h.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        h.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        h
    }

    /// The exponential map of a twist held for unit time.
    pub fn exp(twist: &Motion) -> Self {
        let rotation = exp_so3(&twist.angular);
        let translation = left_jacobian_so3(&twist.angular) * twist.linear;
        Self { rotation, translation }
    }

    /// The logarithm: the twist that [`Se3::exp`] maps to `self`.
    pub fn log(&self) -> Motion {
        let angular = log_so3(&self.rotation);
        let linear = left_jacobian_inv_so3(&angular) * self.translation;
        Motion { linear, angular }
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.rotation.iter().all(|x| x.is_finite()) && self.translation.iter().all(|x| x.is_finite())
    }
}

impl Mul for Se3 {
    type Output = Se3;
    #[inline]
    fn mul(self, b: Se3) -> Se3 {
        Se3 { rotation: self.rotation * b.rotation, translation: self.rotation * b.translation + self.translation }
    }
}

impl Mul<&Se3> for &Se3 {
    type Output = Se3;
    #[inline]
    fn mul(self, b: &Se3) -> Se3 {
        Se3 { rotation: self.rotation * b.rotation, translation: self.rotation * b.translation + self.translation }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector6;

    fn sample() -> Se3 {
        Se3::new(exp_so3(&Vector3::new(0.3, -1.2, 0.5)), Vector3::new(0.1, -0.4, 0.25))
    }

    #[test]
    fn exp_log_round_trip() {
        for angle in [0.0, 1e-9, 0.4, 2.5, std::f64::consts::PI - 1e-6] {
            let t = Motion::new(Vector3::new(0.3, -0.2, 0.9), Vector3::new(0.2, 0.9, -0.3).normalize() * angle);
            let back = Se3::exp(&t).log();
            assert!((back.to_vector() - t.to_vector()).norm() < 1e-7, "angle {angle}");
        }
    }

    #[test]
    fn actions_agree_with_adjoint_and_invert() {
        let m = sample();
        let v = Motion::new(Vector3::new(1.0, 2.0, -0.5), Vector3::new(-0.3, 0.7, 0.2));
        let av = m.act_motion(&v);
        let ad = m.adjoint() * v.to_vector();
        assert!((av.to_vector() - ad).norm() < 1e-14);
        assert!((m.act_inv_motion(&av).to_vector() - v.to_vector()).norm() < 1e-14);
        let f = Force::new(Vector3::new(0.4, -1.0, 2.0), Vector3::new(0.1, 0.0, -0.2));
        // power is frame invariant
        assert!(
            (m.act_force(&f).linear.dot(&av.linear) + m.act_force(&f).angular.dot(&av.angular) - v.dot(&f)).abs()
                < 1e-13
        );
        assert!((m.act_inv_force(&m.act_force(&f)).to_vector() - f.to_vector()).norm() < 1e-14);
        assert!(((m * m.inverse()).to_homogeneous() - Matrix4::identity()).norm() < 1e-14);
        let _ = Vector6::<f64>::zeros();
    }

    #[test]
    fn inertia_transform_preserves_kinetic_energy() {
        let y = Inertia::from_com(
            0.7,
            Vector3::new(0.01, -0.02, 0.03),
            Matrix3::new(2e-3, 1e-4, 0.0, 1e-4, 3e-3, -2e-4, 0.0, -2e-4, 1.5e-3),
        );
        let m = sample();
        let v = Motion::new(Vector3::new(0.2, -0.1, 0.4), Vector3::new(1.0, -2.0, 0.5));
        let e_b = v.dot(&y.mul_motion(&v));
        let va = m.act_motion(&v);
        let e_a = va.dot(&m.act_inertia(&y).mul_motion(&va));
        assert!((e_a - e_b).abs() < 1e-14, "{e_a} vs {e_b}");
        assert!((m.act_inertia(&y).com() - m.transform_point(&y.com())).norm() < 1e-14);
    }
}
