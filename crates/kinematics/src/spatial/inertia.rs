//! Spatial inertia of a rigid body.

use nalgebra::{Matrix3, Vector3};
use std::ops::{Add, AddAssign};

use super::{Force, Motion, skew};

/// The spatial inertia of a rigid body about a frame's origin, stored in the
/// form that adds linearly: mass `m`, first moment `h = m c` (c the centre of
/// mass) and the rotational inertia `I_o` about the origin (not the centre
/// of mass).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inertia {
    /// Mass (kg).
    pub mass: f64,
    /// First moment of mass `m c` (kg·m).
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame's origin (kg·m²).
    pub rotational: Matrix3<f64>,
}

impl Inertia {
    /// No mass.
    pub const ZERO: Self = Self {
        mass: 0.0,
        first_moment: Vector3::new(0.0, 0.0, 0.0),
        rotational: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// From mass, centre of mass and the rotational inertia about the centre
    /// of mass (in the frame's axes), by the parallel-axis theorem.
    pub fn from_com(mass: f64, com: Vector3<f64>, inertia_at_com: Matrix3<f64>) -> Self {
        let c = skew(&com);
        Self { mass, first_moment: com * mass, rotational: inertia_at_com - c * c * mass }
    }

    /// The centre of mass (the origin if massless).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 { self.first_moment / self.mass } else { Vector3::zeros() }
    }

    /// The rotational inertia about the centre of mass.
    pub fn inertia_at_com(&self) -> Matrix3<f64> {
        let c = skew(&self.com());
        self.rotational + c * c * self.mass
    }

    /// The momentum `I v` of a body moving with twist `v`.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        Force {
            linear: v.linear * self.mass - self.first_moment.cross(&v.angular),
            angular: self.rotational * v.angular + self.first_moment.cross(&v.linear),
        }
    }
}

impl Add for Inertia {
    type Output = Inertia;
    #[inline]
    fn add(self, o: Inertia) -> Inertia {
        Inertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            rotational: self.rotational + o.rotational,
        }
    }
}

impl AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}
