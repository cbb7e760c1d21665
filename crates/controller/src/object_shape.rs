//! Object geometry.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The shape of a held object, in its own frame (origin at the centre).
/// The paper's three shapes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObjectShape {
    /// A cube of edge `side` (m), faces normal to the frame axes.
    Cube {
        /// Edge length (m).
        side: f64,
    },
    /// A cylinder along the frame's z axis.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Height (m).
        height: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
}

impl ObjectShape {
    /// Where the ray from the centre along `direction` leaves the surface,
    /// and the outward unit normal there. `direction` need not be unit.
    pub fn ray_exit(&self, direction: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let d = direction.normalize();
        match *self {
            ObjectShape::Sphere { radius } => (d * radius, d),
            ObjectShape::Cube { side } => {
                let i = if d.x.abs() >= d.y.abs() && d.x.abs() >= d.z.abs() {
                    0
                } else if d.y.abs() >= d.z.abs() {
                    1
                } else {
                    2
                };
                let t = 0.5 * side / d[i].abs();
                let mut n = Vector3::zeros();
                n[i] = d[i].signum();
                (d * t, n)
            }
            ObjectShape::Cylinder { radius, height } => {
                let rxy = (d.x * d.x + d.y * d.y).sqrt();
                let t_side = if rxy > 1e-12 { radius / rxy } else { f64::INFINITY };
                let t_cap = if d.z.abs() > 1e-12 { 0.5 * height / d.z.abs() } else { f64::INFINITY };
                if t_side <= t_cap {
                    (d * t_side, Vector3::new(d.x / rxy, d.y / rxy, 0.0))
                } else {
                    (d * t_cap, Vector3::new(0.0, 0.0, d.z.signum()))
                }
            }
        }
    }

    /// The outward unit normal of the surface where it is nearest to `p`, a
    /// point outside the solid (its own frame): the direction from the
    /// solid's closest point to `p`. A point inside (or on the surface)
    /// takes the normal where the ray from the centre through it leaves.
    pub fn normal_towards(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let closest = match *self {
            ObjectShape::Sphere { radius } => {
                let n = p.norm();
                if n > radius { p * (radius / n) } else { *p }
            }
            ObjectShape::Cube { side } => p.map(|x| x.clamp(-0.5 * side, 0.5 * side)),
            ObjectShape::Cylinder { radius, height } => {
                let rxy = (p.x * p.x + p.y * p.y).sqrt();
                let s = if rxy > radius { radius / rxy } else { 1.0 };
                Vector3::new(p.x * s, p.y * s, p.z.clamp(-0.5 * height, 0.5 * height))
            }
        };
        let d = p - closest;
        let n = d.norm();
        if n > 1e-9 { d / n } else { self.ray_exit(p).1 }
    }

    /// The rotational inertia of a solid of this shape and `mass` about its
    /// centre, in its own frame (kg·m²).
    pub fn inertia(&self, mass: f64) -> Matrix3<f64> {
        match *self {
            ObjectShape::Sphere { radius } => Matrix3::identity() * (0.4 * mass * radius * radius),
            ObjectShape::Cube { side } => Matrix3::identity() * (mass * side * side / 6.0),
            ObjectShape::Cylinder { radius, height } => {
                let ixx = mass * (3.0 * radius * radius + height * height) / 12.0;
                Matrix3::from_diagonal(&Vector3::new(ixx, ixx, 0.5 * mass * radius * radius))
            }
        }
    }

    /// A short description, e.g. `cube 50 mm`.
    pub fn label(&self) -> String {
        match *self {
            ObjectShape::Cube { side } => format!("cube {:.0} mm", side * 1e3),
            ObjectShape::Cylinder { radius, height } => {
                format!("cylinder r{:.0}x{:.0} mm", radius * 1e3, height * 1e3)
            }
            ObjectShape::Sphere { radius } => format!("sphere r{:.0} mm", radius * 1e3),
        }
    }

    /// Whether every dimension is positive and finite.
    pub fn is_valid(&self) -> bool {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        match *self {
            ObjectShape::Cube { side } => ok(side),
            ObjectShape::Cylinder { radius, height } => ok(radius) && ok(height),
            ObjectShape::Sphere { radius } => ok(radius),
        }
    }
}

#[cfg(test)]
mod normal_tests {
    use super::*;

    fn close(a: Vector3<f64>, b: Vector3<f64>) -> bool {
        (a - b).norm() < 1e-12
    }

    #[test]
    fn the_normal_towards_a_point_is_the_nearest_surfaces() {
        let s = 1.0 / 2f64.sqrt();
        let ball = ObjectShape::Sphere { radius: 0.03 };
        assert!(close(ball.normal_towards(&Vector3::new(0.0, 0.04, 0.04)), Vector3::new(0.0, s, s)));
        let cube = ObjectShape::Cube { side: 0.05 };
        // Over a face (anywhere above it), over an edge, at a corner.
        assert!(close(cube.normal_towards(&Vector3::new(0.02, -0.024, 0.037)), Vector3::z()));
        assert!(close(cube.normal_towards(&Vector3::new(0.0, 0.035, 0.035)), Vector3::new(0.0, s, s)));
        let corner = cube.normal_towards(&Vector3::new(0.03, 0.03, 0.03));
        assert!(close(corner, Vector3::repeat(1.0 / 3f64.sqrt())));
        let cylinder = ObjectShape::Cylinder { radius: 0.02, height: 0.06 };
        // Beside the round side (radial, whatever the height within it),
        // above a cap, beyond a rim.
        assert!(close(cylinder.normal_towards(&Vector3::new(0.0, -0.03, 0.029)), -Vector3::y()));
        assert!(close(cylinder.normal_towards(&Vector3::new(0.01, 0.005, 0.04)), Vector3::z()));
        assert!(close(cylinder.normal_towards(&Vector3::new(0.03, 0.0, 0.04)), Vector3::new(s, 0.0, s)));
        // A point inside falls back to the ray from the centre.
        assert!(close(cube.normal_towards(&Vector3::new(0.001, 0.0, 0.0)), Vector3::x()));
    }
}
