//! A barrier-method solver for the three-contact grasp-force program, in
//! the null space of the grasp matrix: the fast path of
//! [`crate::GraspForceSolver`], which keeps clarabel as its fallback and as
//! the reference the tests hold it to.
//!
//! With three contacts, `G` (6 x 9) has a 3-dimensional null space spanned
//! by the pairwise squeezes (equal and opposite forces along the line
//! between two contacts). Every solution of `G f = −W` is
//! `f = f₀ + N z` with `f₀ = Gᵀ(GGᵀ)⁻¹(−W)` the minimum-norm one and `N`
//! (9 x 3) an orthonormal basis of the null space, so `‖f‖² = ‖f₀‖² + ‖z‖²`
//! (f₀ ⟂ N) and the program becomes one in `z ∈ R³`:
//!
//! ```text
//! minimise ‖z‖²  subject to  a_r · z ≤ b_r            (27 rows: normal force, ±joint torques)
//!                            u_i(z) ≥ ‖v_i(z)‖        (3 friction cones, affine in z)
//! ```
//!
//! solved by the standard barrier method (Boyd & Vandenberghe §11.3):
//! Newton's method on `t‖z‖² − Σ log(b − a·z) − Σ log(u² − ‖v‖²)` with `t`
//! raised 50-fold per stage until the duality-gap bound `m / t` (m = 27 + 2·3)
//! is below the tolerance, from a strictly feasible start found by a phase I
//! (the same method minimising the largest violation `s` over `(z, s)`).
//! The previous solve's early central point, well inside the constraints,
//! is the next solve's starting guess. Fixed-size arrays only: nothing
//! allocates.

use nalgebra::{Vector3, Vector6};

use crate::contact_state::ContactState;
use crate::grasp_force_solver::{tangents, try_min_norm_forces};

/// Inequality rows: 3 normal-force rows and 2 x 4 torque rows per contact.
const ROWS: usize = 27;
/// Friction cones.
const CONES: usize = 3;
/// The barrier's parameter count (a linear row counts 1, a second-order cone 2).
const M: f64 = (ROWS + 2 * CONES) as f64;
/// Growth of t per stage.
const MU: f64 = 50.0;
/// The warm start is the central point where the gap bound `m / t` is this
/// fraction of the problem's scale (the second stage): inside every
/// constraint by a margin that survives the next solve's small changes.
const WARM_GAP: f64 = 1.0 / MU;

/// Affine pieces in `x ∈ R^N`.
#[derive(Clone, Copy, Debug)]
struct Problem<const N: usize> {
    /// `a_r · x ≤ b_r`.
    a: [[f64; N]; ROWS],
    b: [f64; ROWS],
    /// Cone i: `u = c·x + d ≥ ‖E x + e‖` (E: 2 rows).
    c: [[f64; N]; CONES],
    d: [f64; CONES],
    e_mat: [[[f64; N]; 2]; CONES],
    e_off: [[f64; 2]; CONES],
    /// Objective `quad · ‖x[..3]‖² + lin · x`.
    quad: f64,
    lin: [f64; N],
}

fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl<const N: usize> Problem<N> {
    /// The barrier's value at `x`, or `None` outside the strict interior.
    /// The slacks are multiplied in groups of 8 before each logarithm (one
    /// `ln` per group instead of per slack; slacks stay within 1e-30..1e4,
    /// so a group's product stays well inside f64's range).
    fn barrier(&self, x: &[f64; N]) -> Option<f64> {
        let mut phi = 0.0;
        let mut prod = 1.0;
        for r in 0..ROWS {
            let s = self.b[r] - dot(&self.a[r], x);
            if s <= 0.0 {
                return None;
            }
            prod *= s;
            if r % 8 == 7 {
                phi -= prod.ln();
                prod = 1.0;
            }
        }
        for i in 0..CONES {
            let u = dot(&self.c[i], x) + self.d[i];
            let v0 = dot(&self.e_mat[i][0], x) + self.e_off[i][0];
            let v1 = dot(&self.e_mat[i][1], x) + self.e_off[i][1];
            let dd = u * u - v0 * v0 - v1 * v1;
            if u <= 0.0 || dd <= 0.0 {
                return None;
            }
            prod *= dd;
        }
        Some(phi - prod.ln())
    }

    fn objective(&self, x: &[f64; N]) -> f64 {
        self.quad * x.iter().take(3).map(|v| v * v).sum::<f64>() + dot(&self.lin, x)
    }

    /// `t·objective + barrier`, or `None` outside.
    fn value(&self, t: f64, x: &[f64; N]) -> Option<f64> {
        self.barrier(x).map(|b| t * self.objective(x) + b)
    }

    /// Gradient and Hessian of `t·objective + barrier` at a strictly interior `x`.
    fn derivatives(&self, t: f64, x: &[f64; N]) -> ([f64; N], [[f64; N]; N]) {
        let mut g = [0.0; N];
        let mut h = [[0.0; N]; N];
        for k in 0..N {
            g[k] = t * self.lin[k];
            if k < 3 {
                g[k] += 2.0 * t * self.quad * x[k];
                h[k][k] += 2.0 * t * self.quad;
            }
        }
        for r in 0..ROWS {
            let inv = 1.0 / (self.b[r] - dot(&self.a[r], x));
            let a = &self.a[r];
            for k in 0..N {
                g[k] += a[k] * inv;
                for l in 0..N {
                    h[k][l] += a[k] * a[l] * inv * inv;
                }
            }
        }
        for i in 0..CONES {
            // ψ = −log(u² − ‖v‖²): ∇ψ = −q / D, ∇²ψ = −2 (c cᵀ − Eᵀ E) / D + q qᵀ / D²,
            // q = 2 (u c − Eᵀ v).
            let (c, e) = (&self.c[i], &self.e_mat[i]);
            let u = dot(c, x) + self.d[i];
            let v = [dot(&e[0], x) + self.e_off[i][0], dot(&e[1], x) + self.e_off[i][1]];
            let dd = u * u - v[0] * v[0] - v[1] * v[1];
            let mut q = [0.0; N];
            for k in 0..N {
                q[k] = 2.0 * (u * c[k] - e[0][k] * v[0] - e[1][k] * v[1]);
                g[k] -= q[k] / dd;
            }
            for k in 0..N {
                for l in 0..N {
                    let cc = c[k] * c[l] - e[0][k] * e[0][l] - e[1][k] * e[1][l];
                    h[k][l] += -2.0 * cc / dd + q[k] * q[l] / (dd * dd);
                }
            }
        }
        (g, h)
    }

    /// Newton's method on `t·objective + barrier` from the interior point
    /// `x` (updated in place); returns the steps taken, or `None` if the
    /// Hessian is not positive definite (numerical trouble). `stop` ends it
    /// early (phase I: as soon as the point is feasible with margin).
    fn center(
        &self,
        t: f64,
        x: &mut [f64; N],
        max_steps: u32,
        decrement: f64,
        stop: &dyn Fn(&[f64; N]) -> bool,
    ) -> Option<u32> {
        let mut fx = self.value(t, x)?;
        for step in 0..max_steps {
            if stop(x) {
                return Some(step);
            }
            let (g, h) = self.derivatives(t, x);
            let dx = solve_spd(h, g)?;
            // Newton decrement λ² = gᵀ H⁻¹ g; dx = −H⁻¹ g
            let lambda2: f64 = dot(&g, &dx);
            if lambda2 * 0.5 < decrement {
                return Some(step);
            }
            let mut alpha = 1.0;
            loop {
                let mut y = *x;
                for k in 0..N {
                    y[k] -= alpha * dx[k];
                }
                if let Some(fy) = self.value(t, &y)
                    && fy <= fx - 0.25 * alpha * lambda2
                {
                    *x = y;
                    fx = fy;
                    break;
                }
                alpha *= 0.5;
                if alpha < 1e-12 {
                    return Some(step + 1); // no progress possible: centred as well as floats allow
                }
            }
        }
        Some(max_steps)
    }
}

/// Solves `H x = g` for a symmetric positive definite `H` (Cholesky);
/// `None` if it is not.
fn solve_spd<const N: usize>(mut h: [[f64; N]; N], mut g: [f64; N]) -> Option<[f64; N]> {
    for j in 0..N {
        let mut d = h[j][j];
        for k in 0..j {
            d -= h[j][k] * h[j][k];
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        let d = d.sqrt();
        h[j][j] = d;
        for i in j + 1..N {
            let mut s = h[i][j];
            for k in 0..j {
                s -= h[i][k] * h[j][k];
            }
            h[i][j] = s / d;
        }
    }
    for i in 0..N {
        for k in 0..i {
            g[i] -= h[i][k] * g[k];
        }
        g[i] /= h[i][i];
    }
    for i in (0..N).rev() {
        for k in i + 1..N {
            g[i] -= h[k][i] * g[k];
        }
        g[i] /= h[i][i];
    }
    Some(g)
}

/// What the barrier solver concluded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Outcome {
    /// Forces to the tolerance, and the Newton steps taken.
    Solved { forces: [Vector3<f64>; 3], steps: u32 },
    /// Phase I found no strictly feasible point (the program may be
    /// infeasible, or feasible only on its boundary): let clarabel decide.
    NoInteriorPoint,
    /// Degenerate contacts (collinear, G rank-deficient) or numerical trouble.
    Failed,
}

/// The tripod barrier solver; keeps its warm start between solves.
#[derive(Clone, Debug, Default)]
pub(crate) struct TripodBarrier {
    /// Forces at an early central point of the last solve (well inside every
    /// constraint), the next solve's first guess.
    warm: Option<[Vector3<f64>; 3]>,
}

impl TripodBarrier {
    /// Forgets the warm start.
    pub(crate) fn reset(&mut self) {
        self.warm = None;
    }

    /// Solves the program of [`crate::GraspForceSolver`] for three contacts.
    pub(crate) fn solve(
        &mut self,
        o: &Vector3<f64>,
        contacts: &[ContactState],
        mu: f64,
        fmin: f64,
        w: &Vector6<f64>,
        tolerance: f64,
    ) -> Outcome {
        let Some((f0, basis)) = particular_and_null_space(o, contacts, w) else { return Outcome::Failed };
        let p = build(contacts, mu, fmin, &f0, &basis);
        // starting guess: the last solve's interior point, projected onto this solve's f₀ + N z
        let mut z = [0.0; 3];
        if let Some(warm) = &self.warm {
            for (k, zk) in z.iter_mut().enumerate() {
                *zk = (0..3).map(|i| basis[k][i].dot(&(warm[i] - f0[i]))).sum();
            }
        }
        let mut steps = 0;
        if p.barrier(&z).is_none() {
            // Phase I: minimise s over (z, s) with every constraint relaxed by s.
            let mut q = Problem::<4> {
                a: [[0.0; 4]; ROWS],
                b: p.b,
                c: [[0.0; 4]; CONES],
                d: p.d,
                e_mat: [[[0.0; 4]; 2]; CONES],
                e_off: p.e_off,
                quad: 0.0,
                lin: [0.0, 0.0, 0.0, 1.0],
            };
            let mut worst: f64 = 0.0;
            for r in 0..ROWS {
                q.a[r] = [p.a[r][0], p.a[r][1], p.a[r][2], -1.0];
                worst = worst.max(dot(&p.a[r], &z) - p.b[r]);
            }
            for i in 0..CONES {
                q.c[i] = [p.c[i][0], p.c[i][1], p.c[i][2], 1.0];
                for j in 0..2 {
                    q.e_mat[i][j] = [p.e_mat[i][j][0], p.e_mat[i][j][1], p.e_mat[i][j][2], 0.0];
                }
                let u = dot(&p.c[i], &z) + p.d[i];
                let v = (dot(&p.e_mat[i][0], &z) + p.e_off[i][0]).hypot(dot(&p.e_mat[i][1], &z) + p.e_off[i][1]);
                worst = worst.max(v - u);
            }
            let scale = 1.0 + f0.iter().map(|f| f.norm()).fold(0.0, f64::max);
            let mut x = [z[0], z[1], z[2], worst + scale];
            let margin = -1e-3 * scale;
            let mut t = 1.0 / scale;
            let feasible = |x: &[f64; 4]| x[3] < margin;
            while !feasible(&x) {
                let Some(n) = q.center(t, &mut x, 60, 1e-6, &feasible) else { return Outcome::Failed };
                steps += n;
                if !feasible(&x) && M / t < 1e-9 * scale {
                    return Outcome::NoInteriorPoint;
                }
                t *= MU;
            }
            z = [x[0], x[1], x[2]];
        }
        // Phase II, from the warm start's stage when it started inside, else from the first.
        let scale = 1.0 + f0.iter().map(|f| f.norm_squared()).sum::<f64>();
        let warm_t = WARM_GAP.recip() * M / scale;
        let mut t = if steps == 0 && self.warm.is_some() { warm_t } else { M / scale };
        let mut warm = None;
        loop {
            let last = M / t < tolerance;
            // loose centring on the way, tight on the last stage
            let Some(n) = p.center(t, &mut z, 60, if last { 1e-9 } else { 1e-5 }, &|_| false) else {
                return Outcome::Failed;
            };
            steps += n;
            if warm.is_none() && t >= warm_t {
                warm = Some(forces_of(&f0, &basis, &z));
            }
            if last {
                break;
            }
            t *= MU;
        }
        self.warm = warm.or(self.warm);
        let forces = forces_of(&f0, &basis, &z);
        if forces.iter().all(|f| f.iter().all(|x| x.is_finite())) {
            Outcome::Solved { forces, steps }
        } else {
            Outcome::Failed
        }
    }
}

fn forces_of(f0: &[Vector3<f64>; 3], basis: &[[Vector3<f64>; 3]; 3], z: &[f64; 3]) -> [Vector3<f64>; 3] {
    let mut f = *f0;
    for (k, zk) in z.iter().enumerate() {
        for i in 0..3 {
            f[i] += basis[k][i] * *zk;
        }
    }
    f
}

/// `f₀ = Gᵀ (G Gᵀ)⁻¹ (−W)` and an orthonormal basis of the null space of `G`
/// (three 9-vectors, each as three 3-vectors), from the pairwise squeezes;
/// `None` for collinear contacts.
#[allow(clippy::type_complexity)]
fn particular_and_null_space(
    o: &Vector3<f64>,
    contacts: &[ContactState],
    w: &Vector6<f64>,
) -> Option<([Vector3<f64>; 3], [[Vector3<f64>; 3]; 3])> {
    let p: [Vector3<f64>; 3] = [contacts[0].point, contacts[1].point, contacts[2].point];
    let mut f0 = [Vector3::zeros(); 3];
    if !try_min_norm_forces(o, &p, w, &mut f0) {
        return None;
    }
    // squeezes between contact pairs (0,1), (1,2), (2,0), Gram-Schmidt'ed
    let mut basis = [[Vector3::zeros(); 3]; 3];
    for (k, (a, b)) in [(0usize, 1usize), (1, 2), (2, 0)].into_iter().enumerate() {
        let d = (p[a] - p[b]).try_normalize(1e-9)?;
        let mut v = [Vector3::zeros(); 3];
        v[a] = d;
        v[b] = -d;
        for u in basis.iter().take(k) {
            let proj: f64 = (0..3).map(|i| u[i].dot(&v[i])).sum();
            for i in 0..3 {
                v[i] -= u[i] * proj;
            }
        }
        let norm = (0..3).map(|i| v[i].norm_squared()).sum::<f64>().sqrt();
        if norm < 1e-6 {
            return None;
        }
        for vi in v.iter_mut() {
            *vi /= norm;
        }
        basis[k] = v;
    }
    Some((f0, basis))
}

/// The program's rows in z.
fn build(
    contacts: &[ContactState],
    mu: f64,
    fmin: f64,
    f0: &[Vector3<f64>; 3],
    basis: &[[Vector3<f64>; 3]; 3],
) -> Problem<3> {
    let mut p = Problem::<3> {
        a: [[0.0; 3]; ROWS],
        b: [0.0; ROWS],
        c: [[0.0; 3]; CONES],
        d: [0.0; CONES],
        e_mat: [[[0.0; 3]; 2]; CONES],
        e_off: [[0.0; 2]; CONES],
        quad: 1.0,
        lin: [0.0; 3],
    };
    // a linear function l·f_i of contact i's force, as (coefficients in z, value at z = 0)
    let along = |i: usize, l: &Vector3<f64>| -> ([f64; 3], f64) {
        ([basis[0][i].dot(l), basis[1][i].dot(l), basis[2][i].dot(l)], f0[i].dot(l))
    };
    let mut row = 0;
    for (i, c) in contacts.iter().enumerate().take(3) {
        let n_in = -c.normal.normalize();
        let (t1, t2) = tangents(&n_in);
        // n·f ≥ fmin  ⇔  −n·N z ≤ n·f₀ − fmin
        let (a, v) = along(i, &n_in);
        p.a[row] = a.map(|x| -x);
        p.b[row] = v - fmin;
        row += 1;
        for j in 0..4 {
            let jc: Vector3<f64> = c.jacobian.column(j).into_owned();
            let (a, v) = along(i, &jc);
            let lim = c.torque_limit[j].max(0.0);
            p.a[row] = a;
            p.b[row] = lim - v;
            p.a[row + 1] = a.map(|x| -x);
            p.b[row + 1] = lim + v;
            row += 2;
        }
        let (a, v) = along(i, &(n_in * mu));
        p.c[i] = a;
        p.d[i] = v;
        for (k, t) in [t1, t2].iter().enumerate() {
            let (a, v) = along(i, t);
            p.e_mat[i][k] = a;
            p.e_off[i][k] = v;
        }
    }
    debug_assert_eq!(row, ROWS);
    p
}
