//! The whole slave-side controller: resolved rate, impedance, grasp forces,
//! watchdog.

use nalgebra::{DMatrix, Matrix3x4, Vector3};
use telehand_kinematics::spatial::Se3;
use telehand_kinematics::{Data, Model, frames_forward_kinematics};

use crate::contact_state::ContactState;
use crate::controller_config::ControllerConfig;
use crate::error::{ControllerError, Result, check_finite, check_len};
use crate::finger::Finger;
use crate::finger_chain::FingerChain;
use crate::grasp::Grasp;
use crate::grasp_force_solver::GraspForceSolver;
use crate::grasp_forces::GraspForces;
use crate::impedance::Impedance;
use crate::resolved_rate::ResolvedRate;
use crate::resolved_rate_output::ResolvedRateOutput;
use crate::watchdog::Watchdog;
use crate::watchdog_state::WatchdogState;

/// The controller the daemon runs on the slave side.
///
/// - [`HandController::set_goal`] records a goal pose `T_o` and its stamp.
/// - [`HandController::resolved_rate_step`] (20 Hz): the watchdog, then
///   Algorithm 1 (or a hold), then the grasp forces (SOCP) at the measured
///   state. Between two resolved-rate steps the impedance reference moves
///   linearly from where it was to the new `q_des` at the commanded rate
///   `q̇_des` (so it does not jump); `q̈_des` is the finite difference of
///   successive `q̇_des`.
/// - [`HandController::impedance_step`] (333 Hz or more): the torque.
/// - [`HandController::step`] runs each of the two when due, for callers
///   with one loop.
///
/// Time is always an argument (seconds, any monotonic clock shared with the
/// goal stamps).
pub struct HandController {
    model: Model,
    grasp: Grasp,
    config: ControllerConfig,
    rr: ResolvedRate,
    imp: Impedance,
    gfs: GraspForceSolver,
    wd: Watchdog,
    chains: Vec<FingerChain>,
    data: Data,
    jbuf: DMatrix<f64>,
    goal: Option<Se3>,
    goal_rate: Vector3<f64>,
    seg_start: Vec<f64>,
    seg_qd: Vec<f64>,
    seg_t0: f64,
    qdd_des: Vec<f64>,
    q_ref: Vec<f64>,
    qd_ref: Vec<f64>,
    contacts: Vec<ContactState>,
    pairs: Vec<(Finger, Vector3<f64>)>,
    next_rr: Option<f64>,
    next_imp: Option<f64>,
    start_ramp: Option<StartRamp>,
    pairs_scaled: Vec<(Finger, Vector3<f64>)>,
    /// The reference before a start ramp's blend (the segments run on it).
    q_seg: Vec<f64>,
}

/// A start from a measured pose ([`HandController::ramp_from`]).
#[derive(Clone, Debug)]
struct StartRamp {
    from: Vec<f64>,
    t0: f64,
    duration: f64,
    /// The blend weight at the last reference (0 at the start, 1 at the end).
    weight: f64,
}

impl std::fmt::Debug for HandController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HandController").field("config", &self.config).field("watchdog", &self.wd).finish()
    }
}

impl HandController {
    /// A controller holding `grasp` (its `q_ref` is the initial `q_des`).
    pub fn new(model: Model, grasp: Grasp, config: ControllerConfig) -> Result<Self> {
        config.validate()?;
        let rr = ResolvedRate::new(&model, &grasp, config.resolved_rate.clone())?;
        let imp = Impedance::new(&model, config.impedance.clone())?;
        let fingers: Vec<Finger> = grasp.fingers().collect();
        let gfs = GraspForceSolver::new(&fingers, config.grasp_force.clone())?;
        let wd = Watchdog::new(config.watchdog.clone())?;
        let chains = fingers.iter().map(|f| FingerChain::new(&model, *f)).collect::<Result<Vec<_>>>()?;
        let nv = model.nv;
        let q0 = rr.output().q_des.clone();
        let contacts = chains
            .iter()
            .map(|c| ContactState {
                finger: c.finger,
                point: Vector3::zeros(),
                normal: Vector3::z(),
                jacobian: Matrix3x4::zeros(),
                torque_limit: [0.0; 4],
            })
            .collect();
        Ok(Self {
            data: Data::new(&model),
            jbuf: DMatrix::zeros(6, 4),
            seg_start: q0.clone(),
            seg_qd: vec![0.0; nv],
            seg_t0: 0.0,
            qdd_des: vec![0.0; nv],
            q_ref: q0.clone(),
            qd_ref: vec![0.0; nv],
            pairs: Vec::with_capacity(fingers.len()),
            contacts,
            next_rr: None,
            next_imp: None,
            start_ramp: None,
            pairs_scaled: Vec::with_capacity(fingers.len()),
            q_seg: q0,
            goal: None,
            goal_rate: Vector3::zeros(),
            model,
            grasp,
            config,
            rr,
            imp,
            gfs,
            wd,
            chains,
        })
    }

    /// Records the goal object pose `T_o` stamped `stamp` (s). Returns
    /// false (and ignores it) if it is older than the newest goal or not
    /// finite.
    pub fn set_goal(&mut self, goal: &Se3, stamp: f64) -> bool {
        if !goal.is_finite() || !self.wd.goal_received(stamp) {
            return false;
        }
        self.goal = Some(*goal);
        true
    }

    /// Moves the current goal to `goal`, turning at `rate` (rad/s, world
    /// axes; fed forward with `resolved_rate.feed_forward`), without
    /// counting as a fresh goal for the watchdog: for a goal that follows a
    /// trajectory between the messages that deliver it
    /// ([`HandController::set_goal`] refreshes). Ignored before the first
    /// goal, or when not finite.
    pub fn track(&mut self, goal: &Se3, rate: &Vector3<f64>) -> bool {
        if self.goal.is_none() || !goal.is_finite() || !rate.iter().all(|x| x.is_finite()) {
            return false;
        }
        self.goal = Some(*goal);
        self.goal_rate = *rate;
        true
    }

    /// The resolved-rate step at time `now`: `q` the measured joints,
    /// `object` the measured object pose `T`.
    pub fn resolved_rate_step(&mut self, now: f64, q: &[f64], object: &Se3) -> Result<&ResolvedRateOutput> {
        check_len("q", self.model.nv, q.len())?;
        check_finite("q", q)?;
        if !now.is_finite() || !object.is_finite() {
            return Err(ControllerError::NonFinite { what: "time or object pose" });
        }
        let period = 1.0 / self.config.resolved_rate.rate_hz;
        self.reference_at(now);
        let state = self.wd.step(now);
        match (state, self.goal) {
            (WatchdogState::Tracking, Some(goal)) => {
                self.rr.step_with_rate(&self.model, q, object, &goal, &self.goal_rate, period)?;
            }
            _ => {
                self.rr.hold();
            }
        }
        // New segment from the current reference to the new q_des.
        let out = self.rr.output();
        for i in 0..self.model.nv {
            let qd = (out.q_des[i] - self.q_seg[i]) / period;
            self.qdd_des[i] = (qd - self.seg_qd[i]) / period;
            self.seg_qd[i] = qd;
            self.seg_start[i] = self.q_seg[i];
        }
        self.seg_t0 = now;
        self.solve_grasp(q, object)?;
        self.next_rr = Some(now + period);
        Ok(self.rr.output())
    }

    fn solve_grasp(&mut self, q: &[f64], object: &Se3) -> Result<()> {
        frames_forward_kinematics(&self.model, &mut self.data, q)?;
        let frac = self.config.grasp_force.torque_fraction;
        for ((cs, chain), contact) in self.contacts.iter_mut().zip(&self.chains).zip(&self.grasp.contacts) {
            cs.point = object.transform_point(&contact.point);
            cs.normal = object.rotation * contact.normal;
            cs.jacobian = chain.tip_jacobian(&self.model, &self.data, &mut self.jbuf)?;
            for k in 0..4 {
                cs.torque_limit[k] = chain.effort[k] * frac;
            }
        }
        let obj = &self.grasp.object;
        let z = Vector3::zeros();
        let w = obj.external_wrench(&self.model.gravity, &object.rotation, &z, &z, &z);
        let fmin = self.config.grasp_force.min_normal_force * self.wd.grip();
        self.gfs.solve(&object.translation, &self.contacts, obj.friction, fmin, &w);
        self.pairs.clear();
        let f = self.gfs.forces();
        for (finger, force) in f.fingers.iter().zip(&f.forces) {
            self.pairs.push((*finger, *force));
        }
        Ok(())
    }

    fn reference_at(&mut self, now: f64) {
        let period = 1.0 / self.config.resolved_rate.rate_hz;
        let s = (now - self.seg_t0).clamp(0.0, period);
        let moving = now - self.seg_t0 < period;
        for i in 0..self.model.nv {
            self.q_seg[i] = self.seg_start[i] + self.seg_qd[i] * s;
            self.q_ref[i] = self.q_seg[i];
            self.qd_ref[i] = if moving { self.seg_qd[i] } else { 0.0 };
        }
        if let Some(r) = &mut self.start_ramp {
            // Smoothstep from the measured pose to the controller's own
            // reference: zero velocity at both ends.
            let x = ((now - r.t0) / r.duration).clamp(0.0, 1.0);
            let (w, dw) = (x * x * (3.0 - 2.0 * x), 6.0 * x * (1.0 - x) / r.duration);
            for i in 0..self.model.nv {
                let gap = self.q_ref[i] - r.from[i];
                self.q_ref[i] = r.from[i] + w * gap;
                self.qd_ref[i] = w * self.qd_ref[i] + dw * gap;
            }
            r.weight = w;
            if x >= 1.0 {
                self.start_ramp = None;
            }
        }
    }

    /// Starts from the measured joints `q` at `now`: the impedance
    /// reference begins at `q` and blends into the controller's own
    /// reference (the grasp, then Algorithm 1's `q_des`) over `duration`
    /// seconds with a smoothstep (zero velocity at both ends), and the
    /// grasp forces are scaled in with it. A hand that was not in the grasp
    /// pose is not pulled there at once by the impedance's stiffness.
    pub fn ramp_from(&mut self, q: &[f64], now: f64, duration: f64) -> Result<()> {
        check_len("q", self.model.nv, q.len())?;
        check_finite("q", q)?;
        if !(now.is_finite() && duration.is_finite() && duration > 0.0) {
            return Err(ControllerError::NonFinite { what: "ramp start or duration" });
        }
        self.start_ramp = Some(StartRamp { from: q.to_vec(), t0: now, duration, weight: 0.0 });
        self.reference_at(now);
        Ok(())
    }

    /// Whether a [`HandController::ramp_from`] start is still blending in.
    pub fn is_ramping(&self) -> bool {
        self.start_ramp.is_some()
    }

    /// The impedance step at time `now` with the measured joint state;
    /// returns the torque command (clamped to the effort limits).
    pub fn impedance_step(&mut self, now: f64, q: &[f64], qd: &[f64]) -> Result<&[f64]> {
        if !now.is_finite() {
            return Err(ControllerError::NonFinite { what: "time" });
        }
        self.reference_at(now);
        let moving = now - self.seg_t0 < 1.0 / self.config.resolved_rate.rate_hz;
        let pairs: &[(Finger, Vector3<f64>)] = match (&self.start_ramp, self.config.grasp_forces_enabled) {
            (_, false) => &[],
            (None, true) => &self.pairs,
            (Some(r), true) => {
                self.pairs_scaled.clear();
                self.pairs_scaled.extend(self.pairs.iter().map(|(f, force)| (*f, force * r.weight)));
                &self.pairs_scaled
            }
        };
        let zeros_needed = !moving;
        if zeros_needed {
            self.qdd_des.iter_mut().for_each(|a| *a = 0.0);
        }
        self.next_imp = Some(now + 1.0 / self.config.impedance.rate_hz);
        self.imp.step(&self.model, q, qd, &self.q_ref, &self.qd_ref, &self.qdd_des, pairs)
    }

    /// Runs the resolved-rate step and then the impedance step whenever
    /// each is due at `now`; returns the current torque command.
    pub fn step(&mut self, now: f64, q: &[f64], qd: &[f64], object: &Se3) -> Result<&[f64]> {
        if self.next_rr.is_none_or(|t| now >= t - 1e-9) {
            self.resolved_rate_step(now, q, object)?;
        }
        if self.next_imp.is_none_or(|t| now >= t - 1e-9) {
            self.impedance_step(now, q, qd)?;
        }
        Ok(self.imp.torque())
    }

    /// The last torque command.
    pub fn torque(&self) -> &[f64] {
        self.imp.torque()
    }

    /// The impedance reference `q_des(t)` at the last step.
    pub fn q_des(&self) -> &[f64] {
        &self.q_ref
    }

    /// The last resolved-rate output.
    pub fn resolved_rate_output(&self) -> &ResolvedRateOutput {
        self.rr.output()
    }

    /// The last grasp forces and their status.
    pub fn grasp_forces(&self) -> &GraspForces {
        self.gfs.forces()
    }

    /// The watchdog state at the last resolved-rate step.
    pub fn watchdog_state(&self) -> WatchdogState {
        self.wd.state()
    }

    /// The grip factor (1 = full minimum normal force).
    pub fn grip(&self) -> f64 {
        self.wd.grip()
    }

    /// The grasp.
    pub fn grasp(&self) -> &Grasp {
        &self.grasp
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The configuration.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// The effort limits the torque is clamped to (N·m).
    pub fn effort_limits(&self) -> &[f64] {
        self.imp.effort_limits()
    }
}
