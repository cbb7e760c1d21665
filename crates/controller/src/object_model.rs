//! A held object: shape, mass, friction.

use nalgebra::{Matrix3, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use crate::object_shape::ObjectShape;

/// A held object: its shape, mass and the friction coefficient μ between it
/// and the fingertips (per material; see [`ObjectModel::friction_for`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectModel {
    /// Geometry.
    pub shape: ObjectShape,
    /// Mass (kg).
    pub mass: f64,
    /// Coulomb friction coefficient μ at the fingertip contacts.
    pub friction: f64,
}

impl ObjectModel {
    /// An object.
    pub fn new(shape: ObjectShape, mass: f64, friction: f64) -> Self {
        Self { shape, mass, friction }
    }

    /// Nominal fingertip (silicone-covered) friction coefficients for the
    /// paper's materials: our estimates, not measured. Unknown names give 0.5.
    pub fn friction_for(material: &str) -> f64 {
        match material {
            "metal" => 0.4,
            "plastic" => 0.5,
            "wood" => 0.6,
            "cardboard" => 0.6,
            "rubber" => 0.9,
            _ => 0.5,
        }
    }

    /// Rotational inertia about the centre in the object frame.
    pub fn inertia(&self) -> Matrix3<f64> {
        self.shape.inertia(self.mass)
    }

    /// The external wrench `[f; m]` on the object about its centre, in world
    /// axes: its weight, less the d'Alembert (inertial) wrench of the wanted
    /// motion: `[m g − m a; −(I α + ω × I ω)]`, with `I` rotated into world
    /// axes by `rotation`. The fingers must apply `−W_ext`.
    pub fn external_wrench(
        &self,
        gravity: &Vector3<f64>,
        rotation: &Matrix3<f64>,
        acceleration: &Vector3<f64>,
        angular_velocity: &Vector3<f64>,
        angular_acceleration: &Vector3<f64>,
    ) -> Vector6<f64> {
        let i_world = rotation * self.inertia() * rotation.transpose();
        let f = (gravity - acceleration) * self.mass;
        let m = -(i_world * angular_acceleration + angular_velocity.cross(&(i_world * angular_velocity)));
        Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
    }

    /// Whether the values are usable.
    pub fn is_valid(&self) -> bool {
        self.shape.is_valid()
            && self.mass.is_finite()
            && self.mass >= 0.0
            && self.friction.is_finite()
            && self.friction >= 0.0
    }
}
