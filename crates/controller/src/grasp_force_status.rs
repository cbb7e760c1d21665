//! The outcome of a grasp-force solve.

/// What the last grasp-force solve achieved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum GraspForceStatus {
    /// Not solved yet.
    NotSolved,
    /// Solved to full accuracy.
    Solved,
    /// Solved to reduced accuracy (clarabel's `AlmostSolved`); used.
    AlmostSolved,
    /// No force set satisfies the wrench, cones, minimum normal force and
    /// torque limits. The last feasible forces are kept.
    Infeasible,
    /// The solver stopped without an answer (iterations, numerics) or
    /// returned non-finite values. The last feasible forces are kept.
    SolverError,
}

impl GraspForceStatus {
    /// Whether the forces reported come from this solve.
    pub fn is_ok(self) -> bool {
        matches!(self, GraspForceStatus::Solved | GraspForceStatus::AlmostSolved)
    }
}
