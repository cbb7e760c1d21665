//! Held objects of the synthetic operator.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Shape of a held object.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// A cube; `size` is the edge length.
    Cube,
    /// A cylinder with its axis along the palm's y (across the fingers);
    /// `size` is the diameter, the length is 1.2 x the diameter.
    Cylinder,
    /// A sphere; `size` is the diameter.
    Sphere,
}

impl Shape {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Cube => "cube",
            Shape::Cylinder => "cylinder",
            Shape::Sphere => "sphere",
        }
    }
}

/// A held object: a shape and its size (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectSpec {
    /// Shape.
    pub shape: Shape,
    /// Characteristic size (m): edge of a cube, diameter of a cylinder or
    /// sphere.
    pub size: f64,
}

impl ObjectSpec {
    /// An object.
    pub fn new(shape: Shape, size: f64) -> Self {
        Self { shape, size }
    }

    /// A short name such as `cube-55mm`.
    pub fn name(&self) -> String {
        format!("{}-{:.0}mm", self.shape.name(), self.size * 1000.0)
    }

    /// The twelve objects of the project (after the paper's O1-O12): cubes,
    /// cylinders and spheres of four sizes each between 40 and 90 mm.
    pub fn catalogue() -> Vec<ObjectSpec> {
        let mut v = Vec::new();
        for (shape, sizes) in [
            (Shape::Cube, [0.040, 0.055, 0.070, 0.085]),
            (Shape::Cylinder, [0.045, 0.060, 0.075, 0.090]),
            (Shape::Sphere, [0.040, 0.055, 0.070, 0.085]),
        ] {
            for s in sizes {
                v.push(ObjectSpec::new(shape, s));
            }
        }
        v
    }

    /// The point of the object's surface closest to `d` (both relative to
    /// the object's centre, in the object's frame). Used once, to put the
    /// contacts on the surface.
    pub fn project_to_surface(&self, d: &Vector3<f64>) -> Vector3<f64> {
        let half = 0.5 * self.size;
        match self.shape {
            Shape::Sphere => {
                let n = d.norm();
                if n < 1e-12 { Vector3::new(half, 0.0, 0.0) } else { d * (half / n) }
            }
            Shape::Cube => {
                let inside = d.iter().all(|x| x.abs() <= half);
                if inside {
                    let mut p = *d;
                    let k = d.iamax();
                    p[k] = half.copysign(d[k]);
                    p
                } else {
                    d.map(|x| x.clamp(-half, half))
                }
            }
            Shape::Cylinder => {
                let radial = Vector3::new(d.x, 0.0, d.z);
                let n = radial.norm();
                let r = if n < 1e-12 { Vector3::new(half, 0.0, 0.0) } else { radial * (half / n) };
                let len = 0.6 * self.size;
                Vector3::new(r.x, d.y.clamp(-len, len), r.z)
            }
        }
    }
}
