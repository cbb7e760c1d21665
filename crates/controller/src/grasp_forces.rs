//! The result of a grasp-force solve.

use nalgebra::Vector3;

use crate::finger::Finger;
use crate::grasp_force_status::GraspForceStatus;

/// Contact forces (the forces the fingertips apply to the object, world
/// axes) and their split into the equilibrating part `pinv(G) (−W_ext)` and
/// the internal (null-space of `G`) part.
#[derive(Clone, Debug, PartialEq)]
pub struct GraspForces {
    /// Which finger each force belongs to.
    pub fingers: Vec<Finger>,
    /// `f_i` (N): equilibrium plus internal.
    pub forces: Vec<Vector3<f64>>,
    /// The minimum-norm part `pinv(G) (−W_ext)` (N).
    pub equilibrium: Vec<Vector3<f64>>,
    /// The null-space part `f − pinv(G)(−W_ext)` (N); `G` maps it to zero.
    pub internal: Vec<Vector3<f64>>,
    /// The status of the solve that produced these forces, or of the last
    /// solve when it failed (the forces are then the last feasible ones).
    pub status: GraspForceStatus,
    /// Whether `forces` come from an earlier solve (the last one failed).
    pub stale: bool,
    /// Solver iterations of the last solve (clarabel's interior-point
    /// iterations, or the barrier method's Newton steps).
    pub iterations: u32,
    /// The solver that produced the last solve's result.
    pub method: crate::GraspForceMethod,
}

impl GraspForces {
    pub(crate) fn zeros(fingers: Vec<Finger>) -> Self {
        let k = fingers.len();
        Self {
            fingers,
            forces: vec![Vector3::zeros(); k],
            equilibrium: vec![Vector3::zeros(); k],
            internal: vec![Vector3::zeros(); k],
            status: GraspForceStatus::NotSolved,
            stale: true,
            iterations: 0,
            method: crate::GraspForceMethod::Clarabel,
        }
    }

    /// The smallest inward normal component over the contacts, given the
    /// outward normals (N).
    pub fn min_normal_force(&self, normals: &[Vector3<f64>]) -> f64 {
        self.forces.iter().zip(normals).map(|(f, n)| -f.dot(n)).fold(f64::INFINITY, f64::min)
    }
}
