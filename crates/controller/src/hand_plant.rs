//! A simulated hand: forward dynamics of the URDF model.

use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use telehand_kinematics::spatial::{Motion, Se3};
use telehand_kinematics::{
    Data, Model, cholesky_in_place, cholesky_solve_in_place, crba, forward_dynamics, frames_forward_kinematics,
    nonlinear_effects,
};

use crate::error::{Result, check_finite, check_len};
use crate::finger_chain::FingerChain;
use crate::grasp::Grasp;
use crate::grasp_force_solver::min_norm_contact_forces;
use crate::hand_state::HandState;
use crate::plant_config::PlantConfig;
use crate::sticking_object::StickingObject;

/// Most projected Gauss-Seidel sweeps for the joints' Coulomb impulses (a
/// hand's chains are independent, so a few suffice).
const FRICTION_SWEEPS: usize = 50;

struct HeldObject {
    object: StickingObject,
    chains: Vec<FingerChain>,
    normals_obj: Vec<Vector3<f64>>,
    tip_radius: f64,
    mass: f64,
    prev_residual: [Vector3<f64>; 4],
    forces: [Vector3<f64>; 4],
}

/// The hand plant: torque in, joint state (and object pose) out.
///
/// Each substep (at most [`PlantConfig::max_substep`]):
/// 1. fingertip positions by forward kinematics; the object pose is refitted
///    to them ([`StickingObject`]);
/// 2. each fingertip feels `−k e − d ė` (`e`: its offset from the rigid
///    fit) plus its minimum-norm share of the object's weight, mapped to
///    the joints by `Jᵀ`;
/// 3. `q̈ = M⁻¹ (τ − C − g + τ_contact)` (forward dynamics of the kinematics
///    crate, Cholesky);
/// 4. semi-implicit Euler, `v += dt q̈`, with the URDF joint damping and
///    Coulomb friction applied implicitly as joint torques through the full
///    mass matrix (the friction sticks a joint whose velocity it can stop
///    within the substep: the stable limit of a `tanh` smoothing; see
///    `joint_friction`), then `q += dt v`;
/// 5. hard joint limits: `q` clamped, the velocity into the limit zeroed.
///
/// The input torque is clamped to the URDF effort limits. Allocation-free
/// after construction.
pub struct HandPlant {
    model: Model,
    data: Data,
    config: PlantConfig,
    q: Vec<f64>,
    v: Vec<f64>,
    tau: Vec<f64>,
    tau_total: Vec<f64>,
    effort: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    damping: Vec<f64>,
    friction: Vec<f64>,
    /// Joint-friction workspace: `M + h B` (then its Cholesky factor), its
    /// inverse, the velocities and the Coulomb impulses.
    fa: DMatrix<f64>,
    fa_inv: DMatrix<f64>,
    fv: DVector<f64>,
    fcol: DVector<f64>,
    fp: Vec<f64>,
    /// Per joint (velocity index), the joints of its chain from the base
    /// (ascending): the mass matrix, its factor and its inverse are zero
    /// between chains, so the friction solve stays within one.
    coupled: Vec<Vec<usize>>,
    jbuf: DMatrix<f64>,
    held: Option<HeldObject>,
    time: f64,
}

impl std::fmt::Debug for HandPlant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HandPlant").field("time", &self.time).field("q", &self.q).finish()
    }
}

impl HandPlant {
    /// A free hand (no object) at rest at `q0`.
    pub fn new(model: Model, q0: &[f64], config: PlantConfig) -> Result<Self> {
        config.validate()?;
        check_len("q0", model.nv, q0.len())?;
        check_finite("q0", q0)?;
        let nv = model.nv;
        let joints = &model.joints[1..];
        let lower = model.lower_limits();
        let upper = model.upper_limits();
        let q = q0.iter().zip(lower.iter().zip(&upper)).map(|(q, (l, u))| q.clamp(*l, *u)).collect();
        Ok(Self {
            data: Data::new(&model),
            config,
            q,
            v: vec![0.0; nv],
            tau: vec![0.0; nv],
            tau_total: vec![0.0; nv],
            effort: joints.iter().map(|j| j.limits.effort).collect(),
            lower,
            upper,
            damping: joints.iter().map(|j| j.dynamics.damping).collect(),
            friction: joints.iter().map(|j| j.dynamics.friction).collect(),
            fa: DMatrix::zeros(nv, nv),
            fa_inv: DMatrix::zeros(nv, nv),
            fv: DVector::zeros(nv),
            fcol: DVector::zeros(nv),
            fp: vec![0.0; nv],
            coupled: coupled_joints(&model),
            jbuf: DMatrix::zeros(6, 4),
            held: None,
            time: 0.0,
            model,
        })
    }

    /// The hand at `grasp.q_ref` holding the grasp's object (sticking
    /// contacts).
    pub fn with_grasp(model: Model, grasp: &Grasp, config: PlantConfig) -> Result<Self> {
        let mut plant = Self::new(model, &grasp.q_ref, config)?;
        let chains = grasp.fingers().map(|f| FingerChain::new(&plant.model, f)).collect::<Result<Vec<_>>>()?;
        plant.held = Some(HeldObject {
            object: StickingObject::new(grasp),
            chains,
            normals_obj: grasp.contacts.iter().map(|c| c.normal).collect(),
            tip_radius: grasp.tip_radius,
            mass: grasp.object.mass,
            prev_residual: [Vector3::zeros(); 4],
            forces: [Vector3::zeros(); 4],
        });
        frames_forward_kinematics(&plant.model, &mut plant.data, &plant.q)?;
        plant.refit(0.0);
        Ok(plant)
    }

    /// Advances by `dt` seconds under joint torques `tau` (clamped to the
    /// effort limits), in substeps of at most `max_substep`.
    pub fn step(&mut self, tau: &[f64], dt: f64) -> Result<()> {
        let nv = self.model.nv;
        check_len("tau", nv, tau.len())?;
        check_finite("tau", tau)?;
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(crate::ControllerError::NonFinite { what: "dt" });
        }
        for i in 0..nv {
            self.tau[i] = tau[i].clamp(-self.effort[i], self.effort[i]);
        }
        if dt == 0.0 {
            return Ok(());
        }
        let n = (dt / self.config.max_substep).ceil().max(1.0) as usize;
        let h = dt / n as f64;
        for _ in 0..n {
            self.substep(h)?;
        }
        Ok(())
    }

    /// The velocity after one substep `h` under the URDF's joint damping
    /// `b` and Coulomb friction `f_c`, both as joint torques through the
    /// full mass matrix (a torque on one joint of a chain moves the others
    /// too), left in `fv`:
    /// `(M + h B) v⁺ = M (v + h q̈) − p`, with the Coulomb impulses
    /// `|p_j| ≤ h f_c,j` opposing `v⁺_j` (a joint whose friction can stop
    /// it sticks), solved by projected Gauss-Seidel on `(M + h B)⁻¹`.
    fn joint_friction(&mut self, h: f64, arm: f64) -> Result<()> {
        let nv = self.model.nv;
        // fv = M_a (v + h q̈), M_a = M + armature.
        for i in 0..nv {
            let mut s = 0.0;
            for &j in &self.coupled[i] {
                let m = self.data.m[(i, j)] + if i == j { arm } else { 0.0 };
                s += m * (self.v[j] + h * self.data.ddq[j]);
            }
            self.fv[i] = s;
        }
        self.fa.copy_from(&self.data.m);
        for k in 0..nv {
            self.fa[(k, k)] += arm + h * self.damping[k];
        }
        cholesky_in_place(&mut self.fa, "the mass matrix plus joint damping")?;
        cholesky_solve_in_place(&self.fa, &mut self.fv);
        if self.friction.iter().all(|f| *f == 0.0) {
            return Ok(());
        }
        // (M + h B)⁻¹ column by column, each within its chain: forward and
        // back substitution with the factor over the chain's joints.
        for j in 0..nv {
            let chain = &self.coupled[j];
            for &i in chain {
                let mut s = if i == j { 1.0 } else { 0.0 };
                for &k in chain.iter().take_while(|&&k| k < i) {
                    s -= self.fa[(i, k)] * self.fcol[k];
                }
                self.fcol[i] = s / self.fa[(i, i)];
            }
            for &i in chain.iter().rev() {
                let mut s = self.fcol[i];
                for &k in chain.iter().filter(|&&k| k > i) {
                    s -= self.fa[(k, i)] * self.fa_inv[(k, j)];
                }
                self.fa_inv[(i, j)] = s / self.fa[(i, i)];
            }
        }
        self.fp.iter_mut().for_each(|p| *p = 0.0);
        for _ in 0..FRICTION_SWEEPS {
            let mut change = 0.0f64;
            for j in 0..nv {
                let limit = h * self.friction[j];
                if limit == 0.0 {
                    continue;
                }
                let p = (self.fp[j] + self.fv[j] / self.fa_inv[(j, j)]).clamp(-limit, limit);
                let dp = p - self.fp[j];
                if dp != 0.0 {
                    self.fp[j] = p;
                    for &i in &self.coupled[j] {
                        self.fv[i] -= self.fa_inv[(i, j)] * dp;
                    }
                    change = change.max(dp.abs() / limit);
                }
            }
            if change < 1e-9 {
                break;
            }
        }
        Ok(())
    }

    fn substep(&mut self, h: f64) -> Result<()> {
        let nv = self.model.nv;
        self.tau_total.copy_from_slice(&self.tau);
        if self.held.is_some() {
            frames_forward_kinematics(&self.model, &mut self.data, &self.q)?;
            self.refit(h);
            self.contact_torques(h)?;
        }
        let arm = self.config.armature;
        if arm > 0.0 {
            nonlinear_effects(&self.model, &mut self.data, &self.q, &self.v)?;
            crba(&self.model, &mut self.data, &self.q)?;
            for k in 0..nv {
                self.data.ddq[k] = self.tau_total[k] - self.data.nle[k];
            }
            self.data.m_chol.copy_from(&self.data.m);
            for k in 0..nv {
                self.data.m_chol[(k, k)] += arm;
            }
            cholesky_in_place(&mut self.data.m_chol, "the mass matrix plus armature")?;
            cholesky_solve_in_place(&self.data.m_chol, &mut self.data.ddq);
        } else {
            forward_dynamics(&self.model, &mut self.data, &self.q, &self.v, &self.tau_total)?;
        }
        self.joint_friction(h, arm)?;
        for k in 0..nv {
            let mut v = self.fv[k];
            let mut q = self.q[k] + h * v;
            if q <= self.lower[k] {
                q = self.lower[k];
                v = v.max(0.0);
            } else if q >= self.upper[k] {
                q = self.upper[k];
                v = v.min(0.0);
            }
            self.q[k] = q;
            self.v[k] = v;
        }
        self.time += h;
        Ok(())
    }

    fn refit(&mut self, h: f64) {
        let Some(held) = self.held.as_mut() else { return };
        let mut tips = [Vector3::zeros(); 4];
        for (t, c) in tips.iter_mut().zip(&held.chains) {
            *t = c.tip_position(&self.data);
        }
        held.object.update(&tips[..held.chains.len()], h);
    }

    fn contact_torques(&mut self, h: f64) -> Result<()> {
        let Some(held) = self.held.as_mut() else { return Ok(()) };
        let k = held.chains.len();
        let pose = *held.object.pose();
        let mut weight = [Vector3::zeros(); 4];
        if self.config.object_weight && held.mass > 0.0 {
            let mut points = [Vector3::zeros(); 4];
            for i in 0..k {
                points[i] = held.object.tip_target(i) - pose.rotation * held.normals_obj[i] * held.tip_radius;
            }
            let g = self.model.gravity * held.mass;
            let w_grav = Vector6::new(g.x, g.y, g.z, 0.0, 0.0, 0.0);
            // Fingers must apply pinv(G)(−W); the object pushes back with the opposite.
            min_norm_contact_forces(&pose.translation, &points[..k], &w_grav, &mut weight[..k]);
            for w in weight.iter_mut().take(k) {
                *w = -*w;
            }
        }
        for i in 0..k {
            let chain = &held.chains[i];
            let e = chain.tip_position(&self.data) - held.object.tip_target(i);
            let de = if h > 0.0 { (e - held.prev_residual[i]) / h } else { Vector3::zeros() };
            held.prev_residual[i] = e;
            let f = -e * self.config.contact_stiffness - de * self.config.contact_damping + weight[i];
            held.forces[i] = f;
            let j = chain.tip_jacobian(&self.model, &self.data, &mut self.jbuf)?;
            let t = j.transpose() * f;
            for c in 0..4 {
                self.tau_total[chain.idx[c]] += t[c];
            }
        }
        Ok(())
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Joint positions (rad).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Joint velocities (rad/s).
    pub fn v(&self) -> &[f64] {
        &self.v
    }

    /// The last input torque after the effort clamp (N·m).
    pub fn applied_torque(&self) -> &[f64] {
        &self.tau
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The object pose `T`, if an object is held.
    pub fn object_pose(&self) -> Option<Se3> {
        self.held.as_ref().map(|h| *h.object.pose())
    }

    /// The object twist `[v; ω]` (world axes), if an object is held.
    pub fn object_twist(&self) -> Option<Motion> {
        self.held.as_ref().map(|h| *h.object.twist())
    }

    /// The forces the object exerts on each fingertip (N, world axes, contact order).
    pub fn contact_forces(&self) -> &[Vector3<f64>] {
        match &self.held {
            Some(h) => &h.forces[..h.chains.len()],
            None => &[],
        }
    }

    /// A snapshot.
    pub fn state(&self) -> HandState {
        HandState {
            time: self.time,
            q: self.q.clone(),
            v: self.v.clone(),
            tau: self.tau.clone(),
            object_pose: self.object_pose(),
        }
    }

    /// Sets the joint state (clamped to the limits); the object is refitted.
    pub fn set_state(&mut self, q: &[f64], v: &[f64]) -> Result<()> {
        check_len("q", self.model.nv, q.len())?;
        check_len("v", self.model.nv, v.len())?;
        check_finite("q", q)?;
        check_finite("v", v)?;
        for i in 0..q.len() {
            self.q[i] = q[i].clamp(self.lower[i], self.upper[i]);
            self.v[i] = v[i];
        }
        if self.held.is_some() {
            frames_forward_kinematics(&self.model, &mut self.data, &self.q)?;
            self.refit(0.0);
        }
        Ok(())
    }
}

/// For each joint (velocity index), the joints of the same chain from the
/// base, ascending: those below the same child of the base body. The mass
/// matrix couples only these (a hand's fingers are independent).
fn coupled_joints(model: &Model) -> Vec<Vec<usize>> {
    let root = |mut id: usize| {
        while model.joints[id].parent != 0 {
            id = model.joints[id].parent;
        }
        id
    };
    let roots: Vec<usize> = (1..model.joints.len()).map(root).collect();
    (0..model.nv).map(|i| (0..model.nv).filter(|&j| roots[j] == roots[i]).collect()).collect()
}
