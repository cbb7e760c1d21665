//! The resolved-rate loop: the paper's Algorithm 1.

use nalgebra::{DMatrix, Vector3};
use telehand_kinematics::spatial::{Se3, so3::log_so3};
use telehand_kinematics::{Data, Model, frames_forward_kinematics};

use crate::error::{ControllerError, Result, check_finite, check_len};
use crate::finger_chain::{FingerChain, adaptive_damping, damped_solve};
use crate::grasp::Grasp;
use crate::object_shape::ObjectShape;
use crate::resolved_rate_config::ResolvedRateConfig;
use crate::resolved_rate_output::ResolvedRateOutput;
use crate::slip_compensation::SlipCompensation;

/// Algorithm 1: from the object pose `T` and the goal `T_o`, the object
/// twist, the fingertip twists through `J_o`, joint rates through the damped
/// pseudo-inverse of `J_RH`, and `q_des += η q̇ Δt`.
///
/// `J_RH` (3k x 16, the stacked positional fingertip Jacobians) is block
/// diagonal because each fingertip moves only with its own chain, so its
/// damped pseudo-inverse is the block-diagonal of the fingers' 3 x 4 damped
/// pseudo-inverses; each finger gets its own adaptive damping, so one finger
/// near a singularity does not slow the others. Allocation-free after
/// [`ResolvedRate::new`].
#[derive(Clone, Debug)]
pub struct ResolvedRate {
    config: ResolvedRateConfig,
    chains: Vec<FingerChain>,
    data: Data,
    jbuf: DMatrix<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    vmax: Vec<f64>,
    mid: Vec<f64>,
    qdot: Vec<f64>,
    out: ResolvedRateOutput,
    /// The object's shape and the fingertip radius, for the contact points
    /// ([`ResolvedRateConfig::rolling_contacts`]).
    shape: ObjectShape,
    tip_radius: f64,
    /// The share of each commanded axis the object realises
    /// ([`ResolvedRateConfig::slip_compensation_s`]).
    slip: SlipCompensation,
}

impl ResolvedRate {
    /// A loop for `grasp`'s touching fingers; `q_des` starts at `grasp.q_ref`.
    pub fn new(model: &Model, grasp: &Grasp, config: ResolvedRateConfig) -> Result<Self> {
        config.validate()?;
        let chains = grasp.fingers().map(|f| FingerChain::new(model, f)).collect::<Result<Vec<_>>>()?;
        let nv = model.nv;
        let m = config.position_margin;
        let lower: Vec<f64> = model.lower_limits().iter().map(|l| l + m).collect();
        let upper: Vec<f64> = model.upper_limits().iter().map(|u| u - m).collect();
        let vmax = model.joints[1..].iter().map(|j| j.limits.velocity * config.velocity_fraction).collect();
        let mid = model.lower_limits().iter().zip(model.upper_limits().iter()).map(|(l, u)| 0.5 * (l + u)).collect();
        let mut out = ResolvedRateOutput::new(nv);
        check_len("grasp q_ref", nv, grasp.q_ref.len())?;
        for i in 0..nv {
            out.q_des[i] = grasp.q_ref[i].clamp(lower[i], upper[i]);
        }
        let slip = SlipCompensation::new(config.slip_compensation_s);
        Ok(Self {
            config,
            chains,
            data: Data::new(model),
            jbuf: DMatrix::zeros(6, 4),
            lower,
            upper,
            vmax,
            mid,
            qdot: vec![0.0; nv],
            shape: grasp.object.shape,
            tip_radius: grasp.tip_radius,
            slip,
            out,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ResolvedRateConfig {
        &self.config
    }

    /// The last output (`q_des` is the current desired configuration).
    pub fn output(&self) -> &ResolvedRateOutput {
        &self.out
    }

    /// Sets `q_des` (clamped to the limits), zeroes `q̇_des` and forgets the
    /// measured slip.
    pub fn reset(&mut self, q_des: &[f64]) -> Result<()> {
        check_len("q_des", self.out.q_des.len(), q_des.len())?;
        check_finite("q_des", q_des)?;
        self.slip.reset();
        for i in 0..q_des.len() {
            self.out.q_des[i] = q_des[i].clamp(self.lower[i], self.upper[i]);
            self.out.qd_des[i] = 0.0;
        }
        Ok(())
    }

    /// Holds `q_des` where it is: `q̇_des = 0`, no integration.
    pub fn hold(&mut self) -> &ResolvedRateOutput {
        self.out.qd_des.iter_mut().for_each(|v| *v = 0.0);
        self.out.object_twist = [0.0; 6];
        self.slip.pause();
        &self.out
    }

    /// One step of period `dt` (s): `q` is the measured joint position
    /// (for the Jacobians), `object` the measured object pose `T`, `goal`
    /// the goal pose `T_o`.
    pub fn step(&mut self, model: &Model, q: &[f64], object: &Se3, goal: &Se3, dt: f64) -> Result<&ResolvedRateOutput> {
        self.step_with_rate(model, q, object, goal, &Vector3::zeros(), dt)
    }

    /// [`ResolvedRate::step`] toward a goal that moves at `goal_rate`
    /// (rad/s, world axes): with [`ResolvedRateConfig::feed_forward`] the
    /// commanded object twist is `goal_rate + η · error`, capped in speed.
    pub fn step_with_rate(
        &mut self,
        model: &Model,
        q: &[f64],
        object: &Se3,
        goal: &Se3,
        goal_rate: &Vector3<f64>,
        dt: f64,
    ) -> Result<&ResolvedRateOutput> {
        let nv = self.out.q_des.len();
        check_len("q", nv, q.len())?;
        check_finite("q", q)?;
        if !(object.is_finite() && goal.is_finite()) {
            return Err(ControllerError::NonFinite { what: "object or goal pose" });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ControllerError::NonFinite { what: "dt" });
        }
        let c = &self.config;
        // ω_des = log(Rᵀ R_o), body frame of the object; into world axes.
        let e_body = log_so3(&(object.rotation.transpose() * goal.rotation));
        let e_world = object.rotation * e_body;
        let e_pos = if c.track_position { goal.translation - object.translation } else { Vector3::zeros() };
        // The commanded object twist is η · error (plus the goal's own rate
        // when fed forward), capped in speed: the speed the object is to
        // realise.
        if !goal_rate.iter().all(|x| x.is_finite()) {
            return Err(ControllerError::NonFinite { what: "goal rate" });
        }
        let mut w = e_world * c.eta;
        if c.feed_forward {
            w += goal_rate * feed_forward_share(&e_world, goal_rate, c.feed_forward_lead_rad);
        }
        // The shape's cap, and how much faster than it the fingers may go.
        let (cap, headroom) = match self.shape {
            ObjectShape::Sphere { .. } => {
                let own = c.sphere_max_angular_speed;
                (if own > 0.0 { own } else { c.max_angular_speed }, c.sphere_slip_speed_headroom)
            }
            _ => (c.max_angular_speed, c.slip_speed_headroom),
        };
        cap_norm(&mut w, cap);
        // What the object did with the last command, and this one scaled
        // to make up the share it does not realise, the fingers at most
        // the shape's headroom times as fast as its cap.
        self.slip.update(&object.rotation, dt);
        w = self.slip.compensate(&w);
        cap_norm(&mut w, cap * headroom);
        let mut v = e_pos * c.eta;
        cap_norm(&mut v, c.max_linear_speed);
        frames_forward_kinematics(model, &mut self.data, q)?;
        self.qdot.iter_mut().for_each(|x| *x = 0.0);
        let mut smin_all = f64::INFINITY;
        for chain in &self.chains {
            // $_RH = J_o $_o: v_i = v_o + ω_o × (p_i − p_o).
            // With rolling contacts the point is the contact, a tip radius
            // from the tip centre toward the object's nearest surface.
            let p = chain.tip_position(&self.data);
            let (point, mut j) = if c.rolling_contacts {
                let local = object.rotation.transpose() * (p - object.translation);
                let contact = p - object.rotation * self.shape.normal_towards(&local) * self.tip_radius;
                (contact, chain.point_jacobian(model, &self.data, &contact, &mut self.jbuf)?)
            } else {
                (p, chain.tip_jacobian(model, &self.data, &mut self.jbuf)?)
            };
            let mut vi = v + w.cross(&(point - object.translation));
            // Joint limits by active set: a joint this step would carry past
            // its limit goes only as far as the limit and leaves the solve;
            // the finger's other joints (four for three tip directions) make
            // up the rest of the tip's velocity.
            let mut rate = [0.0; 4];
            let mut fixed = [false; 4];
            let mut smin = f64::INFINITY;
            // The secondary motion toward mid-range, through the null space:
            // `q̇ = J⁺(v − J z) + z` moves the tip by `v` whatever `z` is.
            let mut z = nalgebra::Vector4::zeros();
            for k in 0..4 {
                z[k] = c.null_space_gain * (self.mid[chain.idx[k]] - self.out.q_des[chain.idx[k]]);
            }
            for _ in 0..4 {
                let (l2, s) = adaptive_damping(&j, c.lambda_max, c.singular_epsilon);
                smin = s;
                let dq = damped_solve(&j, &(vi - j * z), l2) + z;
                for k in (0..4).filter(|&k| !fixed[k]) {
                    rate[k] = dq[k];
                }
                let leaving = (0..4).find(|&k| {
                    let (i, next) = (chain.idx[k], self.out.q_des[chain.idx[k]] + dq[k] * dt);
                    !fixed[k] && (next > self.upper[i] || next < self.lower[i])
                });
                let Some(k) = leaving else { break };
                let i = chain.idx[k];
                let q = self.out.q_des[i];
                rate[k] = ((q + dq[k] * dt).clamp(self.lower[i], self.upper[i]) - q) / dt;
                vi -= j.column(k) * rate[k];
                j.column_mut(k).fill(0.0);
                z[k] = 0.0;
                fixed[k] = true;
            }
            smin_all = smin_all.min(smin);
            for k in 0..4 {
                self.qdot[chain.idx[k]] = rate[k];
            }
        }
        // Uniform scaling to the velocity limits keeps the direction.
        let mut scale: f64 = 1.0;
        for i in 0..nv {
            let a = self.qdot[i].abs();
            if a > self.vmax[i] {
                scale = scale.min(self.vmax[i] / a);
            }
        }
        // Position limits, where the fingers' own redundancy (above) could
        // not keep a joint inside: the largest fraction of the step that
        // keeps every joint inside, applied to all joints so the fingertips
        // still move as one rigid body with the object (a clamped finger
        // with the others moving on would squeeze or tear the grasp).
        let mut alpha: f64 = 1.0;
        for i in 0..nv {
            let d = self.qdot[i] * scale * dt;
            let old = self.out.q_des[i];
            if d > 0.0 && old + d > self.upper[i] {
                alpha = alpha.min(((self.upper[i] - old) / d).max(0.0));
            } else if d < 0.0 && old + d < self.lower[i] {
                alpha = alpha.min(((self.lower[i] - old) / d).max(0.0));
            }
        }
        let limited = scale < 1.0 || alpha < 1.0;
        self.out.limiting_joint = None;
        if alpha < 1.0 {
            self.out.limiting_joint = (0..nv).find(|&i| {
                let d = self.qdot[i] * scale * dt;
                (d > 0.0 && self.out.q_des[i] + d > self.upper[i] - 1e-12)
                    || (d < 0.0 && self.out.q_des[i] + d < self.lower[i] + 1e-12)
            });
        }
        for i in 0..nv {
            let old = self.out.q_des[i];
            let new = (old + self.qdot[i] * scale * alpha * dt).clamp(self.lower[i], self.upper[i]);
            self.out.q_des[i] = new;
            self.out.qd_des[i] = (new - old) / dt;
        }
        self.out.orientation_error_body = e_body;
        self.out.orientation_error_world = e_world;
        self.out.position_error = goal.translation - object.translation;
        self.out.object_twist = [v.x, v.y, v.z, w.x, w.y, w.z];
        self.out.realised_share = self.slip.realised();
        self.slip.sent(&object.rotation, &(w * scale * alpha));
        self.out.min_singular_value = smin_all;
        self.out.limited = limited;
        Ok(&self.out)
    }
}

/// `x` scaled down, direction kept, to a norm of at most `cap`.
fn cap_norm(x: &mut Vector3<f64>, cap: f64) {
    let n = x.norm();
    if n > cap {
        *x *= cap / n;
    }
}

/// The share of the goal's rate fed forward: 1 while the object trails its
/// goal (or is level with it) along that rate, falling to 0 as it leads by
/// `lead_rad` (`error` is the goal less the object, as a rotation vector;
/// `lead_rad` 0: always 1).
fn feed_forward_share(error: &Vector3<f64>, goal_rate: &Vector3<f64>, lead_rad: f64) -> f64 {
    let speed = goal_rate.norm();
    if lead_rad <= 0.0 || speed == 0.0 {
        return 1.0;
    }
    let lead = -error.dot(goal_rate) / speed;
    (1.0 - lead / lead_rad).clamp(0.0, 1.0)
}
