//! The grasp-force second-order-cone program (clarabel).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{Matrix6, Vector3, Vector6};
use telehand_kinematics::spatial::so3::skew;

use crate::contact_state::ContactState;
use crate::error::{ControllerError, Result};
use crate::finger::Finger;
use crate::grasp_force_config::GraspForceConfig;
use crate::grasp_force_status::GraspForceStatus;
use crate::grasp_forces::GraspForces;

/// Chooses contact forces `f_i` (world axes) by the convex program
///
/// ```text
/// minimise   Σ |f_i|²
/// subject to G f = −W_ext                     (6 equations)
///            ‖f_i − (n̂_i·f_i) n̂_i‖ ≤ μ n̂_i·f_i  (a second-order cone per contact)
///            n̂_i·f_i ≥ f_min                  (minimum normal force)
///            |J_iᵀ f_i| ≤ τ_max               (per joint, both signs)
/// ```
///
/// with `n̂_i` the inward normal, `G = [I … I; [p_i − p_o]× …]`. The result
/// is `pinv(G)(−W_ext)` plus a null-space part, both reported.
///
/// The clarabel problem is built once, on the first solve, with a fixed
/// sparsity pattern (presolve off, structural zeros kept); later solves
/// overwrite `A` and `b` in place (`update_A`, `update_b`) unless
/// [`GraspForceConfig::rebuild_each_solve`] is set. Clarabel itself may
/// allocate inside `solve`; see BENCHMARKS.md for the measured time.
///
/// On an infeasible or failed solve the status says so and the forces
/// stay those of the last feasible solve (zero if none); nothing is NaN.
pub struct GraspForceSolver {
    config: GraspForceConfig,
    k: usize,
    solver: Option<DefaultSolver<f64>>,
    p: CscMatrix<f64>,
    q: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    g: [[f64; 12]; 6],
    out: GraspForces,
    barrier: crate::tripod_barrier::TripodBarrier,
}

impl std::fmt::Debug for GraspForceSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GraspForceSolver").field("config", &self.config).field("contacts", &self.k).finish()
    }
}

const ROWS_PER_COL: usize = 6 + 1 + 8 + 3;

impl GraspForceSolver {
    /// A solver for these fingers' contacts (at most four).
    pub fn new(fingers: &[Finger], config: GraspForceConfig) -> Result<Self> {
        config.validate()?;
        let k = fingers.len();
        if !(1..=4).contains(&k) {
            return Err(ControllerError::Solver(format!("1 to 4 contacts supported, got {k}")));
        }
        let n = 3 * k;
        let m = 6 + 9 * k + 3 * k;
        let p = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), vec![2.0; n]);
        let mut colptr = Vec::with_capacity(n + 1);
        let mut rowval = Vec::with_capacity(n * ROWS_PER_COL);
        for c in 0..n {
            colptr.push(rowval.len());
            let i = c / 3;
            rowval.extend(0..6);
            rowval.push(6 + i);
            rowval.extend((6 + k + 8 * i)..(6 + k + 8 * i + 8));
            rowval.extend((6 + 9 * k + 3 * i)..(6 + 9 * k + 3 * i + 3));
        }
        colptr.push(rowval.len());
        let nnz = rowval.len();
        let a = CscMatrix::new(m, n, colptr, rowval, vec![0.0; nnz]);
        let mut cones = vec![SupportedConeT::ZeroConeT(6), SupportedConeT::NonnegativeConeT(9 * k)];
        cones.extend((0..k).map(|_| SupportedConeT::SecondOrderConeT(3)));
        Ok(Self {
            config,
            k,
            solver: None,
            p,
            q: vec![0.0; n],
            a,
            b: vec![0.0; m],
            cones,
            g: [[0.0; 12]; 6],
            out: GraspForces::zeros(fingers.to_vec()),
            barrier: Default::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &GraspForceConfig {
        &self.config
    }

    /// The last result.
    pub fn forces(&self) -> &GraspForces {
        &self.out
    }

    /// Solves for the contacts (in the order given at construction) about
    /// the object centre `object_position`, with friction `mu`, minimum
    /// normal force `min_normal` (N) and the external wrench `w_ext` on the
    /// object (`[f; m]`, world axes, about its centre).
    pub fn solve(
        &mut self,
        object_position: &Vector3<f64>,
        contacts: &[ContactState],
        mu: f64,
        min_normal: f64,
        w_ext: &Vector6<f64>,
    ) -> &GraspForces {
        let ok_inputs = contacts.len() == self.k
            && mu.is_finite()
            && mu >= 0.0
            && min_normal.is_finite()
            && w_ext.iter().all(|x| x.is_finite())
            && object_position.iter().all(|x| x.is_finite())
            && contacts.iter().all(|c| {
                c.point.iter().chain(c.normal.iter()).chain(c.jacobian.iter()).all(|x| x.is_finite())
                    && c.normal.norm() > 0.5
            });
        if !ok_inputs {
            self.fail(GraspForceStatus::SolverError, 0);
            return &self.out;
        }
        self.fill(object_position, contacts, mu, min_normal, w_ext);
        if self.k == 3 && self.config.method == crate::GraspForceMethod::Barrier {
            use crate::tripod_barrier::Outcome;
            match self.barrier.solve(object_position, contacts, mu, min_normal, w_ext, self.config.tolerance) {
                Outcome::Solved { forces, steps } => {
                    self.out.forces.copy_from_slice(&forces);
                    self.split_equilibrium(w_ext);
                    self.out.status = GraspForceStatus::Solved;
                    self.out.stale = false;
                    self.out.iterations = steps;
                    self.out.method = crate::GraspForceMethod::Barrier;
                    return &self.out;
                }
                // no interior point (maybe infeasible) or trouble: clarabel decides
                Outcome::NoInteriorPoint | Outcome::Failed => self.barrier.reset(),
            }
        }
        let rebuild = self.config.rebuild_each_solve || self.solver.is_none();
        if rebuild {
            let settings = DefaultSettings::<f64> {
                verbose: false,
                presolve_enable: false,
                input_sparse_dropzeros: false,
                max_iter: self.config.max_iterations,
                // A 9-variable problem is well conditioned enough to skip
                // clarabel's iterative refinement and equilibration (84 ->
                // 53 us); the tolerance is in newtons (BENCHMARKS.md).
                iterative_refinement_enable: false,
                equilibrate_enable: false,
                tol_gap_abs: self.config.tolerance,
                tol_gap_rel: self.config.tolerance,
                tol_feas: self.config.tolerance,
                ..DefaultSettings::default()
            };
            match DefaultSolver::new(&self.p, &self.q, &self.a, &self.b, &self.cones, settings) {
                Ok(s) => self.solver = Some(s),
                Err(_) => {
                    self.solver = None;
                    self.fail(GraspForceStatus::SolverError, 0);
                    return &self.out;
                }
            }
        } else if let Some(s) = self.solver.as_mut() {
            let upd = s.update_A(&self.a.nzval).and_then(|_| s.update_b(&self.b));
            if upd.is_err() {
                self.solver = None;
                self.fail(GraspForceStatus::SolverError, 0);
                return &self.out;
            }
        }
        let solver = self.solver.as_mut().expect("built above");
        solver.solve();
        let sol = &solver.solution;
        let status = match sol.status {
            SolverStatus::Solved => GraspForceStatus::Solved,
            SolverStatus::AlmostSolved => GraspForceStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible
            | SolverStatus::AlmostPrimalInfeasible
            | SolverStatus::DualInfeasible
            | SolverStatus::AlmostDualInfeasible => GraspForceStatus::Infeasible,
            _ => GraspForceStatus::SolverError,
        };
        let iterations = sol.iterations;
        if !status.is_ok() || !sol.x.iter().all(|x| x.is_finite()) {
            let st = if status.is_ok() { GraspForceStatus::SolverError } else { status };
            self.fail(st, iterations);
            return &self.out;
        }
        for i in 0..self.k {
            self.out.forces[i] = Vector3::new(sol.x[3 * i], sol.x[3 * i + 1], sol.x[3 * i + 2]);
        }
        self.split_equilibrium(w_ext);
        self.out.status = status;
        self.out.stale = false;
        self.out.iterations = iterations;
        self.out.method = crate::GraspForceMethod::Clarabel;
        &self.out
    }

    fn fail(&mut self, status: GraspForceStatus, iterations: u32) {
        self.out.status = status;
        self.out.stale = true;
        self.out.iterations = iterations;
    }

    /// Writes `A` (in the fixed CSC order) and `b`.
    fn fill(&mut self, o: &Vector3<f64>, contacts: &[ContactState], mu: f64, fmin: f64, w: &Vector6<f64>) {
        let k = self.k;
        let nz = &mut self.a.nzval;
        let mut idx = 0;
        for (i, c) in contacts.iter().enumerate() {
            let r = skew(&(c.point - o));
            let n_in = -c.normal.normalize();
            let (t1, t2) = tangents(&n_in);
            for d in 0..3 {
                for row in 0..3 {
                    let v = if row == d { 1.0 } else { 0.0 };
                    nz[idx] = v;
                    self.g[row][3 * i + d] = v;
                    idx += 1;
                }
                for row in 0..3 {
                    nz[idx] = r[(row, d)];
                    self.g[3 + row][3 * i + d] = r[(row, d)];
                    idx += 1;
                }
                nz[idx] = -n_in[d];
                idx += 1;
                for j in 0..4 {
                    nz[idx] = c.jacobian[(d, j)];
                    nz[idx + 1] = -c.jacobian[(d, j)];
                    idx += 2;
                }
                nz[idx] = -mu * n_in[d];
                nz[idx + 1] = -t1[d];
                nz[idx + 2] = -t2[d];
                idx += 3;
            }
            self.b[6 + i] = -fmin;
            for j in 0..4 {
                let lim = c.torque_limit[j].max(0.0);
                self.b[6 + k + 8 * i + 2 * j] = lim;
                self.b[6 + k + 8 * i + 2 * j + 1] = lim;
            }
            for s in 0..3 {
                self.b[6 + 9 * k + 3 * i + s] = 0.0;
            }
        }
        for r in 0..6 {
            self.b[r] = -w[r];
        }
    }

    /// `f_eq = Gᵀ (G Gᵀ)⁻¹ (−W)`, the minimum-norm solution, and the rest.
    fn split_equilibrium(&mut self, w: &Vector6<f64>) {
        let n = 3 * self.k;
        let mut ggt = Matrix6::zeros();
        for r in 0..6 {
            for s in 0..6 {
                ggt[(r, s)] = (0..n).map(|c| self.g[r][c] * self.g[s][c]).sum();
            }
        }
        let y = match ggt.cholesky() {
            Some(ch) => ch.solve(&(-w)),
            None => Vector6::zeros(),
        };
        for i in 0..self.k {
            let mut f = Vector3::zeros();
            for d in 0..3 {
                f[d] = (0..6).map(|r| self.g[r][3 * i + d] * y[r]).sum();
            }
            self.out.equilibrium[i] = f;
            self.out.internal[i] = self.out.forces[i] - f;
        }
    }
}

/// Two unit tangents completing `n` to a right-handed basis.
pub(crate) fn tangents(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let a = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let t1 = n.cross(&a).normalize();
    let t2 = n.cross(&t1);
    (t1, t2)
}

/// The minimum-norm forces `pinv(G)(−W_ext)` alone (no cones, no limits):
/// the paper's `G⁺ W` without null-space forces, for comparison. Writes
/// one force per point into `out`; allocation-free.
pub fn min_norm_contact_forces(
    object_position: &Vector3<f64>,
    points: &[Vector3<f64>],
    w_ext: &Vector6<f64>,
    out: &mut [Vector3<f64>],
) {
    if !try_min_norm_forces(object_position, points, w_ext, out) {
        out.fill(Vector3::zeros());
    }
}

/// `f = Gᵀ (G Gᵀ)⁻¹ (−W)` into `out`; false (and `out` untouched) when
/// `G Gᵀ` is singular (fewer than three non-collinear contacts).
pub(crate) fn try_min_norm_forces(
    object_position: &Vector3<f64>,
    points: &[Vector3<f64>],
    w_ext: &Vector6<f64>,
    out: &mut [Vector3<f64>],
) -> bool {
    let mut ggt = Matrix6::zeros();
    for p in points {
        // G_i = [I; r×], G_i G_iᵀ = [I, r×ᵀ; r×, r× r×ᵀ]
        let r = skew(&(p - object_position));
        let mut gi = Matrix6::zeros();
        gi.fixed_view_mut::<3, 3>(0, 0).copy_from(&nalgebra::Matrix3::identity());
        gi.fixed_view_mut::<3, 3>(0, 3).copy_from(&r.transpose());
        gi.fixed_view_mut::<3, 3>(3, 0).copy_from(&r);
        gi.fixed_view_mut::<3, 3>(3, 3).copy_from(&(r * r.transpose()));
        ggt += gi;
    }
    let Some(ch) = ggt.cholesky() else { return false };
    let y = ch.solve(&(-w_ext));
    for (p, f) in points.iter().zip(out.iter_mut()) {
        let r = skew(&(p - object_position));
        *f = y.fixed_rows::<3>(0).into_owned() + r.transpose() * y.fixed_rows::<3>(3);
    }
    true
}
