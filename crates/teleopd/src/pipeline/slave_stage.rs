//! The slave stage's logic: intents in, the controller (Algorithm 1 and
//! impedance) on the hand plant (the Rust one, integrated here, or an
//! external one whose measured state arrives as messages), hand state and
//! commands out.

use anyhow::{Context, Result};
use nalgebra::Vector3;
use telehand_controller::{
    ControllerConfig, Grasp, GraspSpec, HandController, HandPlant, ObjectModel, ObjectShape, PlantConfig, WatchdogState,
};
use telehand_kinematics::Model;
use telehand_kinematics::spatial::{Se3, exp_so3, log_so3};
use telehand_msgs::{HAND_JOINTS, HandCommand, HandMode, HandState, Header, Intent, PoseMsg};

use crate::clock::Window;
use crate::config::{ClockKind, FeedForwardRate, GraspKind, PlantKind, Resource, SlaveConfig};
use crate::pipeline::{GoalRate, ResponseLag, TrackingTrim};

/// Where the hand's measured state comes from.
enum Plant {
    /// The Rust plant, stepped by the slave with each command.
    Rust(Box<HandPlant>),
    /// A plant process (MuJoCo, hardware): the latest state it published,
    /// and when it arrived.
    External { latest: Option<Box<(HandState, u64)>>, timeout_ns: u64 },
}

/// Where the slave aims along an intent's predicted trajectory at an
/// instant ([`SlaveStage::goal_from`]).
#[derive(Clone, Copy, Debug)]
struct Aim {
    /// The goal's rotation vector.
    goal: Vector3<f64>,
    /// The rate fed forward.
    rate: Vector3<f64>,
    /// How far ahead of the intent's glove sample the goal was taken (ns).
    ahead_ns: u64,
    /// The trajectory at the present: the intent's own delay ahead (without
    /// a trajectory, the goal). Where the rate fed forward is the
    /// present's, that rate, not the goal, drives the object, and the
    /// robot's lag is measured behind this: measured behind the goal, the
    /// lag grew with the reach it chose (to 93-184 ms over the daemon's
    /// 48 s on MuJoCo with the trim on).
    present: Vector3<f64>,
}

#[cfg(test)]
impl Aim {
    fn parts(self) -> (Vector3<f64>, Vector3<f64>, u64) {
        (self.goal, self.rate, self.ahead_ns)
    }
}

/// Robot-side pipeline on the simulated hand.
pub struct SlaveStage {
    ctrl: HandController,
    plant: Plant,
    reference: Se3,
    plant_dt: f64,
    state_period_ns: u64,
    next_state_ns: u64,
    start_ns: Option<u64>,
    /// When (slave clock) the last intent was applied.
    last_intent_applied_ns: u64,
    /// The last intent applied: its predicted trajectory is followed
    /// between messages.
    latest: Option<Intent>,
    /// Whether the master's and the slave's clocks agree (one host, or
    /// hosts kept in step by PTP): each intent's delay is then read from
    /// its stamp; otherwise from the master's estimate.
    shared_clock: bool,
    /// The goal in force (rotation vector since the grasp, palm frame).
    goal_theta: Vector3<f64>,
    /// What the robot's response lag is measured behind: the goal, or with
    /// `slave.feed_forward_rate = "present"` the trajectory at the
    /// intent's own delay (see [`Aim::present`]).
    lag_reference: Vector3<f64>,
    /// How far ahead of the intent's sample the goal was taken (ns).
    goal_lookahead_ns: u64,
    /// The robot's response lag, measured online.
    pub response_lag: ResponseLag,
    /// The object's lag behind the operator's intent, measured online, and
    /// the extra reach that cancels it (shared clock only).
    pub tracking_trim: TrackingTrim,
    /// Whether the trim is fed: a shared clock and `slave.lag_trim_gain`
    /// above 0 (at 0 its fits, every 250 ms on the slave's loop, would
    /// move nothing).
    trimming: bool,
    /// The rate the applied goal moves at (`slave.goal_rate_window_ms`).
    goal_rate: GoalRate,
    /// Where the trajectory's rate is read (`slave.feed_forward_rate`).
    feed_forward_rate: FeedForwardRate,
    /// The largest goal rotation about each palm axis (rad; 0: no limit;
    /// `slave.goal_reach_rad`).
    reach: [f64; 3],
    /// Intents whose goal was held at the grasp's reach.
    pub held_at_reach: u64,
    state_seq: u64,
    command_seq: u64,
    /// Intents dropped: older than the newest applied, duplicates, non-finite.
    pub rejected: u64,
    /// Intents applied.
    pub applied: u64,
    /// Glove-sample-to-application latency of applied intents (ms).
    pub latency_ms: Window,
    /// Angle between the object and its goal (rad).
    pub goal_error: Window,
    /// External plant: ticks without a fresh measured state (zero torque
    /// commanded), and states rejected (non-finite).
    pub plant_stale: u64,
    /// External plant: measured states rejected (non-finite).
    pub plant_rejected: u64,
    /// The controller commands the hand: the Rust plant always; an
    /// external one once a measured pose passed the safe start.
    started: bool,
    start_max_error: f64,
    start_ramp_s: f64,
    /// Why the slave waits instead of commanding an external hand: the URDF
    /// joint furthest from the controller's start pose and how far (rad).
    pub start_blocked: Option<(usize, f64)>,
    /// Ticks the safe start refused (zero torque commanded).
    pub start_refused: u64,
    /// Safe starts passed (the first, and one after each stale spell).
    pub starts: u64,
    haptics: super::HapticMapping,
}

/// The joint furthest from `start` and its distance, if over `bound`.
fn too_far(measured: &[f64], start: &[f64], bound: f64) -> Option<(usize, f64)> {
    let (j, d) = measured
        .iter()
        .zip(start)
        .map(|(m, s)| (m - s).abs())
        .enumerate()
        .fold((0, 0.0), |best, (j, d)| if d > best.1 { (j, d) } else { best });
    (d > bound).then_some((j, d))
}

/// The held object: a cube of side `size`, a cylinder of radius `size/2`
/// and height `size`, or a sphere of radius `size/2`, 50 g, plastic
/// friction; its surface moved in by `inset` (m) for planning the grasp
/// (`slave.grasp_inset_m`). `python/telehand/sim/plant.py` mirrors this.
pub fn object_model(shape: telehand_glove::Shape, size: f64, inset: f64) -> ObjectModel {
    use telehand_glove::Shape;
    let shape = match shape {
        Shape::Cylinder => ObjectShape::Cylinder { radius: size / 2.0 - inset, height: size - 2.0 * inset },
        Shape::Sphere => ObjectShape::Sphere { radius: size / 2.0 - inset },
        Shape::Cube => ObjectShape::Cube { side: size - 2.0 * inset },
    };
    ObjectModel::new(shape, 0.05, ObjectModel::friction_for("plastic"))
}

impl SlaveStage {
    /// The stage for its section of the configuration (`[slave]`).
    pub fn new(config: &SlaveConfig) -> Result<Self> {
        let urdf = Resource::open(&config.urdf).context("slave.urdf")?;
        let model = Model::from_urdf_str(urdf.text()?).with_context(|| format!("slave.urdf: {}", urdf.origin()))?;
        let object = object_model(config.shape, config.size_m, config.grasp_inset_m);
        let spec = match config.grasp {
            GraspKind::Tripod => GraspSpec::tripod(object),
            GraspKind::ByShape => GraspSpec::for_shape(object),
        };
        let grasp = Grasp::build(&model, &spec).context("grasp")?;
        let mut cc: ControllerConfig = config.controller.clone();
        cc.resolved_rate.rate_hz = config.resolved_rate_hz;
        cc.impedance.rate_hz = config.impedance_hz;
        cc.watchdog.timeout = config.goal_timeout_ms * 1e-3;
        let reference = grasp.reference_pose;
        let plant = match config.plant {
            PlantKind::External => Plant::External { latest: None, timeout_ns: (config.plant_timeout_ms * 1e6) as u64 },
            PlantKind::Rust => Plant::Rust(Box::new(
                HandPlant::with_grasp(model.clone(), &grasp, PlantConfig::default()).context("hand plant")?,
            )),
        };
        let ctrl = HandController::new(model, grasp, cc).context("controller")?;
        Ok(Self {
            ctrl,
            plant,
            reference,
            plant_dt: 1.0 / config.plant_hz,
            state_period_ns: (1e9 / config.state_rate_hz) as u64,
            next_state_ns: 0,
            start_ns: None,
            last_intent_applied_ns: 0,
            latest: None,
            shared_clock: config.clock == ClockKind::Shared,
            trimming: config.clock == ClockKind::Shared && config.lag_trim_gain > 0.0,
            goal_theta: Vector3::zeros(),
            lag_reference: Vector3::zeros(),
            goal_lookahead_ns: 0,
            response_lag: ResponseLag::new(config.response_lag_ms * 1e6),
            goal_rate: GoalRate::new((config.goal_rate_window_ms * 1e6) as u64),
            feed_forward_rate: config.feed_forward_rate,
            reach: config.goal_reach_rad,
            held_at_reach: 0,
            tracking_trim: TrackingTrim::new(config.lag_trim_gain, (config.lag_trim_window_ms * 1e6) as u64)
                .bounded(config.lag_trim_max_ms * 1e6),
            state_seq: 0,
            command_seq: 0,
            rejected: 0,
            applied: 0,
            latency_ms: Window::new(1000),
            goal_error: Window::new(1000),
            plant_stale: 0,
            plant_rejected: 0,
            started: config.plant != PlantKind::External,
            start_max_error: config.start_max_error_rad,
            start_ramp_s: config.start_ramp_s,
            start_blocked: None,
            start_refused: 0,
            starts: 0,
            haptics: super::HapticMapping {
                deadband_n: config.feedback_deadband_n,
                full_scale_n: config.feedback_full_scale_n,
            },
        })
    }

    /// How far ahead of its intent's glove sample the goal in force was
    /// taken from the predicted trajectory (ns).
    pub fn goal_lookahead_ns(&self) -> u64 {
        self.goal_lookahead_ns
    }

    /// The goal in force: the object's rotation (rad, rotation vector in
    /// the palm frame) the controller is taking it to.
    pub fn goal_theta(&self) -> [f64; 3] {
        self.goal_theta.into()
    }

    /// Whether the hand state comes from an external plant.
    pub fn has_external_plant(&self) -> bool {
        matches!(self.plant, Plant::External { .. })
    }

    /// An external plant's measured state arrived at `now` (ignored with the
    /// Rust plant). Rejected if not finite, if its object orientation is not
    /// a rotation (the controller could not use it), or if not stamped later
    /// than the latest: ordered by the plant's clock, not its sequence
    /// numbers, which a restarted plant starts again from 0.
    pub fn on_plant_state(&mut self, state: &HandState, now: u64) -> bool {
        let Plant::External { latest, .. } = &mut self.plant else { return false };
        let older = latest.as_ref().is_some_and(|l| state.header.stamp_ns <= l.0.header.stamp_ns);
        let q = state.object.orientation;
        let not_a_rotation = q.iter().map(|c| c * c).sum::<f64>() <= 1e-18; // NaN: `validate` refuses it
        if state.validate().is_err() || not_a_rotation || older {
            self.plant_rejected += 1;
            return false;
        }
        match latest {
            Some(l) => **l = (*state, now), // reuse the box: nothing allocates per message
            None => *latest = Some(Box::new((*state, now))),
        }
        true
    }

    fn seconds(&mut self, now: u64) -> f64 {
        let start = *self.start_ns.get_or_insert(now);
        (now.saturating_sub(start)) as f64 * 1e-9
    }

    /// An intent arrived at `now`. Applied only if finite and stamped later
    /// than every intent applied so far: the link may reorder or duplicate.
    /// Ordered by the master's clock (the glove sample's time), not by
    /// sequence number: a restarted master numbers its intents from 0 again.
    pub fn on_intent(&mut self, intent: &Intent, now: u64) -> bool {
        let older = self.latest.as_ref().is_some_and(|l| intent.header.stamp_ns <= l.header.stamp_ns);
        if intent.validate().is_err() || older {
            self.rejected += 1;
            return false;
        }
        let t = self.seconds(now);
        let aim = self.goal_from(intent, now, now);
        let goals_rate = self.goals_rate(now, aim.goal, intent.horizon_len > 0);
        let (goal, rate, held) = self.within_reach(aim.goal, goals_rate.unwrap_or(aim.rate));
        let pose = self.goal_pose(&goal);
        if !self.ctrl.set_goal(&pose, t) {
            self.rejected += 1;
            return false;
        }
        self.held_at_reach += u64::from(held);
        self.ctrl.track(&pose, &rate);
        self.goal_theta = goal;
        self.lag_reference = self.lag_reference_of(&aim, goal, goals_rate.is_some());
        self.goal_lookahead_ns = aim.ahead_ns;
        if self.trimming {
            self.tracking_trim.push_intent(intent.header.stamp_ns, Vector3::from(intent.theta));
        }
        self.latest = Some(*intent);
        self.last_intent_applied_ns = now;
        self.applied += 1;
        if now >= intent.header.stamp_ns {
            self.latency_ms.push((now - intent.header.stamp_ns) as f64 * 1e-6);
        }
        true
    }

    /// The applied goals' own slope with `goal` at `now`, the rate fed
    /// forward in place of the aim's along a predicted trajectory, where
    /// `slave.goal_rate_window_ms` measures it (once it has a window of
    /// them); `None` otherwise: the aim's rate (the trajectory's slope;
    /// without a trajectory, the intent's own rate, the estimate's slope,
    /// which no later intent revises).
    fn goals_rate(&mut self, now: u64, goal: Vector3<f64>, predicted: bool) -> Option<Vector3<f64>> {
        if !predicted {
            self.goal_rate.reset();
            return None;
        }
        self.goal_rate.push(now, goal);
        self.goal_rate.rate()
    }

    /// `goal` and its `rate` held within the grasp's reach
    /// (`slave.goal_reach_rad`): each limited component at most its reach
    /// either way, and where it is held there, no rate fed forward outward;
    /// and whether any component is held at its reach.
    fn within_reach(&self, mut goal: Vector3<f64>, mut rate: Vector3<f64>) -> (Vector3<f64>, Vector3<f64>, bool) {
        let mut held = false;
        for i in 0..3 {
            let r = self.reach[i];
            if r > 0.0 && goal[i].abs() >= r {
                held = true;
                goal[i] = goal[i].clamp(-r, r);
                if rate[i] * goal[i] > 0.0 {
                    rate[i] = 0.0;
                }
            }
        }
        (goal, rate, held)
    }

    fn goal_pose(&self, theta: &Vector3<f64>) -> Se3 {
        Se3::new(exp_so3(theta) * self.reference.rotation, self.reference.translation)
    }

    /// What the robot's response lag is measured behind once `goal` (held
    /// within the grasp's reach) is in force: the goal itself, or, where
    /// the rate fed forward is the trajectory's at the present (not the
    /// goals' own rate, `goals_rate`), the trajectory at the present, held
    /// within the same reach. There the measured lag is the object's behind
    /// the present; the search starts at 0, so an object that leads it
    /// reads 0, and the trim carries the rest.
    fn lag_reference_of(&self, aim: &Aim, goal: Vector3<f64>, goals_rate: bool) -> Vector3<f64> {
        match self.feed_forward_rate {
            FeedForwardRate::Present if !goals_rate => self.within_reach(aim.present, Vector3::zeros()).0,
            _ => goal,
        }
    }

    /// The goal at `now` from `intent` (which arrived at `arrived`): the
    /// sample of its predicted trajectory that lies the intent's delay plus
    /// the robot's response lag and the trim ahead of its glove sample, per
    /// axis (each axis with its own; linearly interpolated), and the
    /// trajectory's rate there (`slave.feed_forward_rate = "goal"`) or at
    /// the present, the intent's delay plus the trim ahead (`"present"`);
    /// past the horizon's end, its last sample at rest (the hand follows
    /// late, never extrapolates). Without a trajectory (no predictor, or
    /// hold), the intent's goal and its estimated rate.
    fn goal_from(&self, intent: &Intent, now: u64, arrived: u64) -> Aim {
        let n = intent.horizon_len as usize;
        if n == 0 || intent.horizon_period_ns == 0 {
            let goal = Vector3::from(intent.theta_predicted);
            return Aim { goal, rate: Vector3::from(intent.omega), ahead_ns: intent.lookahead_ns, present: goal };
        }
        let delay = if self.shared_clock {
            now.saturating_sub(intent.header.stamp_ns) as f64
        } else {
            // The master's one-way estimate (its lookahead less the response
            // lag it assumed is not known here: use it whole) plus the time
            // since arrival.
            intent.lookahead_ns as f64 + now.saturating_sub(arrived) as f64
        };
        // Each axis reaches as far ahead as the robot trails on it, and as
        // far again as the object was measured to trail the operator's
        // intent (the trim; the predictor's own under-reach).
        let (lag, trim) = if self.shared_clock {
            (self.response_lag.axis_lag_ns(), self.tracking_trim.trim_ns())
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        let period = intent.horizon_period_ns as f64;
        let at =
            |i: usize, axis: usize| -> f64 { if i == 0 { intent.theta[axis] } else { intent.horizon[i - 1][axis] } };
        // The trajectory `ahead` ns past the glove sample (at most its end),
        // and the sample before it.
        let sample = |axis: usize, ahead: f64| -> (f64, usize) {
            let k = (ahead.max(0.0) / period).min(n as f64);
            let i = (k.floor() as usize).min(n - 1);
            (at(i, axis) + (at(i + 1, axis) - at(i, axis)) * (k - i as f64), i)
        };
        let mut aim = Aim { goal: Vector3::zeros(), rate: Vector3::zeros(), ahead_ns: 0, present: Vector3::zeros() };
        let mut furthest = 0.0f64;
        for axis in 0..3 {
            aim.present[axis] = sample(axis, delay).0;
            let ahead = (delay + lag[axis] + trim[axis]).max(0.0);
            if ahead >= n as f64 * period {
                aim.goal[axis] = at(n, axis);
                furthest = furthest.max(n as f64 * period);
                continue;
            }
            let (goal, i) = sample(axis, ahead);
            aim.goal[axis] = goal;
            // The slope at the goal's sample, or at the present's (the
            // trim's further too: where the rate fed forward drives the
            // object, a reach that left it behind would not move it; never
            // further than the goal's sample).
            let j = match self.feed_forward_rate {
                FeedForwardRate::Goal => i,
                FeedForwardRate::Present => sample(axis, delay + trim[axis]).1.min(i),
            };
            aim.rate[axis] = (at(j + 1, axis) - at(j, axis)) / (period * 1e-9);
            furthest = furthest.max(ahead);
        }
        aim.ahead_ns = furthest as u64;
        aim
    }

    /// Advances the controller (and the Rust plant) by one plant period at
    /// `now`; returns the command and, when due, the hand state to publish.
    /// With an external plant and no fresh measured state, the command is
    /// zero torque in `Hold` (or `Idle` before the first state).
    pub fn tick(&mut self, now: u64) -> Result<(HandCommand, Option<HandState>)> {
        let t = self.seconds(now);
        // Between intents the goal moves on along the latest one's
        // predicted trajectory.
        if let Some(intent) = self.latest.as_ref() {
            let aim = self.goal_from(intent, now, self.last_intent_applied_ns);
            let goals_rate = self.goals_rate(now, aim.goal, intent.horizon_len > 0);
            let (goal, rate, _) = self.within_reach(aim.goal, goals_rate.unwrap_or(aim.rate));
            if self.ctrl.track(&self.goal_pose(&goal), &rate) {
                self.goal_theta = goal;
                self.lag_reference = self.lag_reference_of(&aim, goal, goals_rate.is_some());
                self.goal_lookahead_ns = aim.ahead_ns;
            }
        }
        let tau: Option<[f64; HAND_JOINTS]> = match &mut self.plant {
            Plant::Rust(plant) => {
                let pose = plant.object_pose().context("object pose lost")?;
                let tau: [f64; HAND_JOINTS] =
                    self.ctrl.step(t, plant.q(), plant.v(), &pose)?.try_into().context("torque size")?;
                plant.step(&tau, self.plant_dt)?;
                Some(tau)
            }
            Plant::External { latest, timeout_ns } => match latest {
                Some(l) if now.saturating_sub(l.1) <= *timeout_ns => {
                    let s = &l.0;
                    if !self.started {
                        // Safe start: a hand far from where the controller
                        // would start is not commanded; near enough, the
                        // reference ramps from where it is.
                        let blocked = too_far(&s.q, self.ctrl.q_des(), self.start_max_error);
                        if blocked.map(|b| b.0) != self.start_blocked.map(|b| b.0)
                            && let Some((j, d)) = blocked
                        {
                            let name = self.ctrl.model().joint_names().nth(j).unwrap_or("?");
                            tracing::warn!(
                                "slave: not starting: measured joint {name} is {d:.3} rad from the controller's \
                                 start pose (slave.start_max_error_rad = {}); waiting",
                                self.start_max_error
                            );
                        }
                        self.start_blocked = blocked;
                        if blocked.is_none() {
                            self.ctrl.ramp_from(&s.q, t, self.start_ramp_s)?;
                            self.started = true;
                            self.starts += 1;
                            tracing::info!(
                                "slave: starting, ramping from the measured pose over {} s",
                                self.start_ramp_s
                            );
                        }
                    }
                    if self.started {
                        let pose = pose_of(&s.object);
                        Some(self.ctrl.step(t, &s.q, &s.qd, &pose)?.try_into().context("torque size")?)
                    } else {
                        self.start_refused += 1;
                        None
                    }
                }
                _ => {
                    self.plant_stale += 1;
                    // Limp while stale: the hand may have moved; start again safely.
                    self.started = false;
                    None
                }
            },
        };
        let out = self.ctrl.resolved_rate_output();
        if tau.is_some() {
            self.goal_error.push(out.orientation_error_body.norm());
        }
        let never_measured = matches!(self.plant, Plant::External { latest: None, .. });
        let mode = match (tau.is_some(), self.ctrl.watchdog_state()) {
            _ if never_measured || self.start_blocked.is_some() => HandMode::Idle,
            (false, _) => HandMode::Hold,
            (true, WatchdogState::Tracking) => HandMode::Track,
            _ if self.latest.is_none() => HandMode::Idle,
            _ => HandMode::Hold,
        };
        let mut command = HandCommand {
            header: Header { seq: self.command_seq, stamp_ns: now },
            intent_seq: self.latest.as_ref().map_or(0, |i| i.header.seq),
            tau: tau.unwrap_or([0.0; HAND_JOINTS]),
            mode: mode as u32,
            ..HandCommand::default()
        };
        command.q_des.copy_from_slice(self.ctrl.q_des());
        command.qd_des.copy_from_slice(&out.qd_des);
        self.command_seq += 1;
        // Due within half a plant period: a tick that wakes a little early
        // must not hold the state for a whole extra period.
        let half_tick = (self.plant_dt * 0.5e9) as u64;
        let state = if now + half_tick >= self.next_state_ns && !never_measured {
            // On the state rate's own grid, not `now + period`, so the rate
            // does not drift by the wake-up jitter; after a stall the grid
            // starts again from `now`.
            let next = self.next_state_ns + self.state_period_ns;
            self.next_state_ns = if next + half_tick <= now { now + self.state_period_ns } else { next };
            Some(self.state(now)?)
        } else {
            None
        };
        Ok((command, state))
    }

    fn state(&mut self, now: u64) -> Result<HandState> {
        let (pose, q, qd, tau) = match &self.plant {
            Plant::Rust(p) => (p.object_pose().context("object pose lost")?, p.q(), p.v(), p.applied_torque()),
            Plant::External { latest: Some(l), .. } => (pose_of(&l.0.object), &l.0.q[..], &l.0.qd[..], &l.0.tau[..]),
            Plant::External { latest: None, .. } => anyhow::bail!("no measured state from the external plant yet"),
        };
        let rotation: Vector3<f64> = log_so3(&(pose.rotation * self.reference.rotation.transpose()));
        let mut s = HandState {
            header: Header { seq: self.state_seq, stamp_ns: now },
            intent_seq: self.latest.as_ref().map_or(0, |i| i.header.seq),
            object: PoseMsg {
                position: pose.translation.into(),
                orientation: telehand_intent::quaternion_xyzw(&pose.rotation),
            },
            object_rotation: rotation.into(),
            intent_stamp_ns: self.latest.as_ref().map_or(0, |i| i.header.stamp_ns),
            intent_held_ns: now.saturating_sub(self.last_intent_applied_ns),
            response_lag_ns: self.response_lag.lag_ns() as u64,
            goal_lookahead_ns: self.goal_lookahead_ns,
            ..HandState::default()
        };
        // While a safe start ramps the hand in, its object does not follow
        // the goal: no lag is measured.
        if self.latest.is_some()
            && matches!(self.ctrl.watchdog_state(), WatchdogState::Tracking)
            && !self.ctrl.is_ramping()
        {
            self.response_lag.push(now, self.lag_reference, rotation);
            if self.trimming {
                self.tracking_trim.push_object(now, rotation, self.response_lag.axis_lag_ns());
            }
        }
        s.q.copy_from_slice(q);
        s.qd.copy_from_slice(qd);
        s.tau.copy_from_slice(tau);
        s.contact_normal_n = self.contact_normal_forces(&pose);
        s.feedback = self.haptics.feedback(&s.contact_normal_n);
        self.state_seq += 1;
        Ok(s)
    }

    /// The normal force at each fingertip (N, URDF finger order), pressing
    /// only: the Rust plant's contact forces along the grasp's contact
    /// normals at the object's pose, or the external plant's figures.
    fn contact_normal_forces(&self, pose: &Se3) -> [f64; 4] {
        let mut out = [0.0; 4];
        match &self.plant {
            Plant::Rust(p) => {
                for (contact, force) in self.ctrl.grasp().contacts.iter().zip(p.contact_forces()) {
                    let finger = telehand_controller::Finger::ALL.iter().position(|f| *f == contact.finger);
                    if let Some(i) = finger {
                        // The object's force on the fingertip along the outward normal.
                        out[i] = force.dot(&(pose.rotation * contact.normal)).max(0.0);
                    }
                }
            }
            Plant::External { latest: Some(l), .. } => {
                out = l.0.contact_normal_n.map(|f| if f.is_finite() { f.max(0.0) } else { 0.0 })
            }
            Plant::External { latest: None, .. } => {}
        }
        out
    }
}

/// A pose message (quaternion `x, y, z, w`) as an `Se3`.
fn pose_of(p: &PoseMsg) -> Se3 {
    let [x, y, z, w] = p.orientation;
    let rot = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
    Se3::new(rot.to_rotation_matrix().into_inner(), Vector3::from(p.position))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    fn external() -> SlaveStage {
        let mut c = Config::default();
        c.slave.plant = PlantKind::External;
        SlaveStage::new(&c.slave).unwrap()
    }

    const MS: u64 = 1_000_000;

    /// The slave is built from `[slave]` alone: its first guess of its own
    /// response lag is `slave.response_lag_ms`, whatever the master assumes.
    #[test]
    fn the_response_lag_guess_is_the_slaves_own_key() {
        let mut c = Config::default();
        c.master.response_lag_ms = 0.0;
        c.slave.response_lag_ms = 35.0;
        let s = SlaveStage::new(&c.slave).unwrap();
        assert_eq!(s.response_lag.fits(), 0);
        assert_eq!(s.response_lag.lag_ns(), 35e6);
    }

    /// The measured state of a hand at rest in the reference grasp, the
    /// plant's `seq`-th, stamped on its clock `seq` + 1 ms.
    fn at_rest(stage: &SlaveStage, seq: u64) -> HandState {
        let mut s = HandState { header: Header { seq, stamp_ns: (seq + 1) * MS }, ..HandState::default() };
        s.q.copy_from_slice(&stage.ctrl.grasp().q_ref);
        s.object = PoseMsg {
            position: stage.reference.translation.into(),
            orientation: telehand_intent::quaternion_xyzw(&stage.reference.rotation),
        };
        s
    }

    #[test]
    fn external_plant_commands_nothing_until_measured_and_when_stale() {
        let mut s = external();
        assert!(s.has_external_plant());
        let (c, state) = s.tick(1_000_000).unwrap();
        assert_eq!((c.mode, c.tau), (HandMode::Idle as u32, [0.0; HAND_JOINTS]));
        assert!(state.is_none(), "no hand state before the plant's first");
        let m = at_rest(&s, 0);
        assert!(s.on_plant_state(&m, 2_000_000));
        let (c, state) = s.tick(2_000_000).unwrap();
        assert_ne!(c.tau, [0.0; HAND_JOINTS], "the grip squeezes");
        let state = state.expect("due");
        assert_eq!((state.q, state.object), (m.q, m.object), "the plant's measurement, forwarded");
        // 60 ms later without news: stale (timeout 50 ms)
        let (c, _) = s.tick(62_000_000).unwrap();
        assert_eq!((c.mode, c.tau), (HandMode::Hold as u32, [0.0; HAND_JOINTS]));
        assert_eq!(s.plant_stale, 2);
    }

    #[test]
    fn safe_start_refuses_a_far_hand_then_ramps_from_where_a_near_one_is() {
        let mut s = external();
        let q_ref = s.ctrl.grasp().q_ref.clone();
        let mut far = at_rest(&s, 0);
        far.q[13] += 1.0; // the thumb's rotation, 1 rad off (bound 0.8)
        far.q[2] -= 0.5;
        assert!(s.on_plant_state(&far, MS));
        let (c, state) = s.tick(MS).unwrap();
        assert_eq!((c.mode, c.tau), (HandMode::Idle as u32, [0.0; HAND_JOINTS]), "not commanded");
        assert!(state.is_some(), "the measured state is still reported");
        let (joint, d) = s.start_blocked.unwrap();
        assert_eq!(joint, 13);
        assert!((d - 1.0).abs() < 1e-12, "{d}");
        // Still far on the next ticks: still nothing.
        assert!(s.on_plant_state(&at_rest_with(&s, 1, &far.q), 2 * MS));
        assert_eq!(s.tick(2 * MS).unwrap().0.tau, [0.0; HAND_JOINTS]);
        assert_eq!(s.start_refused, 2);
        // The hand comes within the bound: the first reference is exactly where it is.
        let mut near = at_rest(&s, 2);
        near.q[13] += 0.5;
        near.q[2] -= 0.5;
        assert!(s.on_plant_state(&near, 3 * MS));
        let (c, _) = s.tick(3 * MS).unwrap();
        assert_eq!(s.start_blocked, None);
        assert_eq!(c.q_des, near.q, "the ramp starts at the measured pose");
        assert_ne!(c.tau, [0.0; HAND_JOINTS], "commanded");
        // ... and reaches the grasp after slave.start_ramp_s (1 s), the plant held still.
        let mut last = near;
        for k in 0..1100u64 {
            last = at_rest_with(&s, 3 + k, &near.q);
            assert!(s.on_plant_state(&last, (4 + k) * MS));
            s.tick((4 + k) * MS).unwrap();
        }
        let (c, _) = s.tick(1104 * MS).unwrap();
        for (i, (got, want)) in c.q_des.iter().zip(&q_ref).enumerate() {
            assert!((got - want).abs() < 1e-9, "joint {i}: {got} vs {want}");
        }
        assert_eq!((s.starts, last.q[13]), (1, near.q[13]));
    }

    /// `at_rest` with the joints at `q`.
    fn at_rest_with(stage: &SlaveStage, seq: u64, q: &[f64; HAND_JOINTS]) -> HandState {
        let mut s = at_rest(stage, seq);
        s.q = *q;
        s
    }

    /// The Rust plant's hand state after 0.3 s holding its grasp with
    /// `min_normal_force` (N) per contact.
    fn held_with(min_normal_force: f64) -> HandState {
        let mut c = Config::default();
        c.slave.controller.grasp_force.min_normal_force = min_normal_force;
        let mut s = SlaveStage::new(&c.slave).unwrap();
        let mut last = None;
        for k in 0..300u64 {
            if let (_, Some(state)) = s.tick(1_000 * MS + k * MS).unwrap() {
                last = Some(state);
            }
        }
        last.unwrap()
    }

    #[test]
    fn feedback_rises_with_the_squeeze_and_is_zero_without_contact() {
        let (light, firm) = (held_with(0.5), held_with(2.0));
        for state in [&light, &firm] {
            let n = state.contact_normal_n;
            assert!(n[2] == 0.0 && n[3] > 0.0, "ring: no contact; thumb presses: {n:?}");
            let want = super::super::HapticMapping { deadband_n: 0.1, full_scale_n: 3.0 }.feedback(&n);
            assert_eq!(state.feedback, want, "the documented mapping");
            assert_eq!(state.feedback[3..], [0.0, 0.0], "glove ring and little: nothing touched");
        }
        // The thumb (glove finger 0) presses harder in the firmer grasp, and feels it.
        assert!(
            firm.contact_normal_n[3] > light.contact_normal_n[3] + 0.5,
            "{:?} {:?}",
            light.contact_normal_n,
            firm.contact_normal_n
        );
        assert!(firm.feedback[0] > light.feedback[0], "{:?} {:?}", light.feedback, firm.feedback);
    }

    #[test]
    fn external_plant_states_that_are_old_or_not_finite_are_rejected() {
        let mut s = external();
        assert!(s.on_plant_state(&at_rest(&s, 5), 1));
        assert!(!s.on_plant_state(&at_rest(&s, 5), 2), "duplicate");
        assert!(!s.on_plant_state(&at_rest(&s, 4), 3), "older");
        let mut bad = at_rest(&s, 6);
        bad.qd[3] = f64::NAN;
        assert!(!s.on_plant_state(&bad, 4));
        let mut bad = at_rest(&s, 6);
        bad.object.orientation = [0.0; 4];
        assert!(!s.on_plant_state(&bad, 5), "a zero quaternion is no orientation");
        assert_eq!(s.plant_rejected, 4);
        assert!(s.tick(6).is_ok(), "the controller still runs on the last good state");
        // A restarted plant numbers its states from 0 again; its clock goes on.
        let mut restarted = at_rest(&s, 0);
        restarted.header.stamp_ns = 100 * MS;
        assert!(s.on_plant_state(&restarted, 7), "a restarted plant is followed at once");
        // the Rust plant ignores them
        let mut rust = SlaveStage::new(&Config::default().slave).unwrap();
        assert!(!rust.has_external_plant() && !rust.on_plant_state(&at_rest(&s, 7), 5));
    }

    /// An intent for the identity rotation (`Intent::default` is all zeros,
    /// whose quaternion is no rotation).
    fn intent(seq: u64, stamp_ns: u64) -> Intent {
        let identity = PoseMsg::default();
        Intent { header: Header { seq, stamp_ns }, estimated: identity, predicted: identity, ..Intent::default() }
    }

    #[test]
    fn intents_are_ordered_by_the_masters_clock_so_a_restarted_master_is_followed() {
        let mut s = SlaveStage::new(&Config::default().slave).unwrap();
        assert!(s.on_intent(&intent(500, 5_000 * MS), 5_001 * MS));
        assert!(!s.on_intent(&intent(500, 5_000 * MS), 5_002 * MS), "duplicate");
        assert!(!s.on_intent(&intent(499, 4_990 * MS), 5_003 * MS), "reordered by the link");
        // The master restarts: it numbers its intents from 0 again, on the same clock.
        assert!(s.on_intent(&intent(0, 6_000 * MS), 6_001 * MS), "a restarted master is followed at once");
        assert!(s.on_intent(&intent(1, 6_010 * MS), 6_011 * MS));
        // The old master's intent, still in flight, is older than both.
        assert!(!s.on_intent(&intent(501, 5_010 * MS), 6_012 * MS));
        assert_eq!((s.applied, s.rejected), (3, 3));
        let (command, _) = s.tick(6_013 * MS).unwrap();
        assert_eq!(command.intent_seq, 1, "the command names the intent it follows");
    }

    #[test]
    fn hand_states_leave_at_the_state_rate_whatever_the_wake_up_jitter() {
        // The Rust plant at 1 kHz, states at 100 Hz; each tick wakes 0-0.3 ms late.
        let mut s = SlaveStage::new(&Config::default().slave).unwrap();
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        let mut stamps = Vec::new();
        for k in 0..2000u64 {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            let now = 1_000 * MS + k * MS + rng % (3 * MS / 10);
            if let (_, Some(state)) = s.tick(now).unwrap() {
                stamps.push(state.header.stamp_ns);
            }
        }
        // 2 s at 100 Hz; every state ten ticks after the one before.
        assert!((199..=201).contains(&stamps.len()), "{} states in 2 s", stamps.len());
        for w in stamps.windows(2) {
            let gap = w[1] - w[0];
            assert!((97 * MS / 10..=103 * MS / 10).contains(&gap), "a state {gap} ns after the one before");
        }
    }

    /// A trajectory that accelerates about y, θ(τ) = ½ a τ², 10 samples
    /// 10 ms apart.
    fn accelerating_intent(stamp_ns: u64, a: f64) -> Intent {
        let mut i = moving_intent(stamp_ns);
        for k in 1..=10 {
            let tau = k as f64 * 0.01;
            i.horizon[k - 1] = [0.0, 0.5 * a * tau * tau, 0.0];
        }
        i
    }

    /// An intent whose trajectory turns about z at 1 rad/s: θ(t + k·10 ms)
    /// = 0.01·k rad, from θ = 0 at its glove sample.
    fn moving_intent(stamp_ns: u64) -> Intent {
        let identity = PoseMsg::default();
        let mut i = Intent {
            header: Header { seq: 1, stamp_ns },
            estimated: identity,
            predicted: identity,
            ..Intent::default()
        };
        for k in 1..=10 {
            i.horizon[k - 1] = [0.0, 0.0, 0.01 * k as f64];
        }
        i.horizon_len = 10;
        i.horizon_period_ns = 10 * MS;
        i
    }

    /// The slave takes the sample of the trajectory that lies the intent's
    /// own delay plus the measured response lag ahead (interpolated), with
    /// the trajectory's rate; past the horizon, its end at rest.
    #[test]
    fn the_goal_is_the_trajectory_sample_that_matches_each_intents_delay() {
        let s = SlaveStage::new(&Config::default().slave).unwrap();
        let lag = s.response_lag.lag_ns(); // the configured first guess, 20 ms
        assert_eq!(lag, 20e6);
        let stamp = 1_000 * MS;
        let i = moving_intent(stamp);
        // arrived 25 ms after its sample: 25 + 20 = 45 ms ahead -> 0.045 rad
        let (g, w, ahead) = s.goal_from(&i, stamp + 25 * MS, stamp + 25 * MS).parts();
        assert!((g.z - 0.045).abs() < 1e-12 && g.x == 0.0, "{g}");
        assert!((w.z - 1.0).abs() < 1e-9, "{w}");
        assert_eq!(ahead, 45 * MS);
        // the same intent 10 ms later: the goal has moved on 10 ms
        let (g2, _, _) = s.goal_from(&i, stamp + 35 * MS, stamp + 25 * MS).parts();
        assert!((g2.z - 0.055).abs() < 1e-12);
        // 200 ms late: beyond the 100 ms horizon, its end, not moving
        let (g3, w3, _) = s.goal_from(&i, stamp + 200 * MS, stamp + 25 * MS).parts();
        assert_eq!((g3.z, w3.norm()), (0.1, 0.0));
        // no trajectory: the intent's goal and its estimated rate
        let mut plain = moving_intent(stamp);
        plain.horizon_len = 0;
        plain.theta_predicted = [0.0, 0.2, 0.0];
        plain.omega = [0.0, 0.5, 0.0];
        let (g4, w4, _) = s.goal_from(&plain, stamp + 25 * MS, stamp + 25 * MS).parts();
        assert_eq!((g4.y, w4.y), (0.2, 0.5));
    }

    /// `slave.feed_forward_rate = "present"` feeds forward the trajectory's
    /// slope at the present (the intent's delay ahead), not at the goal's
    /// sample; the goal is the same sample either way. On a trajectory
    /// that accelerates, θ(τ) = ½ a τ², the two slopes are a τ at the
    /// midpoints of their 10 ms segments (finite differences of a parabola).
    #[test]
    fn the_present_rate_is_the_trajectorys_slope_at_the_intents_delay() {
        let a = 4.0; // rad/s²
        let stamp = 1_000 * MS;
        let i = accelerating_intent(stamp, a);
        let read = |rate: FeedForwardRate| {
            let mut c = Config::default();
            c.slave.feed_forward_rate = rate;
            let s = SlaveStage::new(&c.slave).unwrap();
            // 25 ms after its sample, the configured 20 ms of response lag:
            // the goal 45 ms ahead.
            s.goal_from(&i, stamp + 25 * MS, stamp + 25 * MS).parts()
        };
        let (goal_at_goal, rate_at_goal, ahead) = read(FeedForwardRate::Goal);
        let (goal_at_present, rate_at_present, ahead_present) = read(FeedForwardRate::Present);
        // the goal: between the samples at 40 and 50 ms, interpolated
        let expected = 0.5 * a * (0.04f64.powi(2) + 0.05f64.powi(2)) / 2.0;
        assert!((goal_at_goal.y - expected).abs() < 1e-12, "{goal_at_goal}");
        assert_eq!((goal_at_present, ahead_present), (goal_at_goal, ahead));
        assert!((rate_at_goal.y - a * 0.045).abs() < 1e-9, "at the goal's sample: {rate_at_goal}");
        assert!((rate_at_present.y - a * 0.025).abs() < 1e-9, "at the present: {rate_at_present}");
        // past the horizon's end the goal rests there, with no rate either way
        let mut c = Config::default();
        c.slave.feed_forward_rate = FeedForwardRate::Present;
        let s = SlaveStage::new(&c.slave).unwrap();
        let (g, w, _) = s.goal_from(&i, stamp + 95 * MS, stamp + 25 * MS).parts();
        assert_eq!((g.y, w.norm()), (i.horizon[9][1], 0.0));
    }

    /// The trim takes the goal further, and with the present's rate, the
    /// sample that rate is read at as well; the robot's lag is then
    /// measured behind the trajectory at the present (the intent's delay
    /// ahead, without the trim), with the goal's rate behind the goal. On
    /// θ(τ) = ½ a τ², 25 ms after the sample, the configured 20 ms of
    /// response lag and a trim of 20 ms: the goal 65 ms ahead, the present
    /// 25 ms, the present's rate read 45 ms ahead.
    #[test]
    fn the_trim_moves_the_presents_rate_and_the_lag_is_measured_behind_the_present() {
        let a = 4.0; // rad/s²
        let stamp = 1_000 * MS;
        let i = accelerating_intent(stamp, a);
        let theta = |tau: f64, k0: f64| {
            // the trajectory between its samples k0 and k0 + 10 ms, interpolated
            let (t0, t1) = (k0, k0 + 0.01);
            let f = (tau - t0) / 0.01;
            0.5 * a * (t0 * t0 + (t1 * t1 - t0 * t0) * f)
        };
        for rate in [FeedForwardRate::Goal, FeedForwardRate::Present] {
            let mut c = Config::default();
            c.slave.feed_forward_rate = rate;
            let mut s = SlaveStage::new(&c.slave).unwrap();
            s.tracking_trim.set_trim_ns(Vector3::new(0.0, 20e6, 0.0));
            let aim = s.goal_from(&i, stamp + 25 * MS, stamp + 25 * MS);
            assert!((aim.goal.y - theta(0.065, 0.06)).abs() < 1e-12, "{rate:?}: goal {}", aim.goal);
            assert_eq!(aim.ahead_ns, 65 * MS);
            assert!((aim.present.y - theta(0.025, 0.02)).abs() < 1e-12, "{rate:?}: present {}", aim.present);
            let (expected_rate, reference) = match rate {
                FeedForwardRate::Goal => (a * 0.065, aim.goal),
                FeedForwardRate::Present => (a * 0.045, aim.present),
            };
            assert!((aim.rate.y - expected_rate).abs() < 1e-9, "{rate:?}: rate {}", aim.rate);
            assert_eq!(s.lag_reference_of(&aim, aim.goal, false), reference, "{rate:?}");
        }
    }

    /// With the present's rate, the slave measures its lag behind the
    /// trajectory at the present. The external plant's object follows the
    /// operator's rotation 30 ms late; the predictor is perfect, the link
    /// 20 ms, and the configured guess takes the goal 60 ms further. The
    /// slave measures 30 ms. Behind the goal it read more, since the goal
    /// leads the present by the lag the slave chose (the goal's rate,
    /// checked with the same plant, measures the lag behind the goal).
    #[test]
    fn with_the_presents_rate_the_robots_lag_is_measured_behind_the_present() {
        let theta = |t: f64| 0.3 * (2.0 * t).sin() + 0.1 * (5.3 * t).sin();
        let measure = |rate: FeedForwardRate| {
            let mut c = Config::default();
            c.slave.plant = PlantKind::External;
            c.slave.feed_forward_rate = rate;
            c.slave.goal_rate_window_ms = 0.0;
            c.slave.response_lag_ms = 60.0;
            let mut s = SlaveStage::new(&c.slave).unwrap();
            let t0 = 1_000 * MS;
            for ms in 0..6_000u64 {
                let now = t0 + ms * MS;
                let t = ms as f64 * 1e-3;
                if ms % 10 == 0 && ms >= 20 {
                    // the intent sampled 20 ms ago, its horizon the truth
                    let stamp = now - 20 * MS;
                    let ts = t - 0.020;
                    let mut i = intent(ms, stamp);
                    i.theta = [0.0, 0.0, theta(ts)];
                    for k in 1..=40 {
                        i.horizon[k - 1] = [0.0, 0.0, theta(ts + k as f64 * 0.01)];
                    }
                    i.horizon_len = 40;
                    i.horizon_period_ns = 10 * MS;
                    assert!(s.on_intent(&i, now));
                }
                // the object: the operator's rotation 30 ms late (still for the ramp's first second)
                let object = if ms < 1_200 { 0.0 } else { theta(t - 0.030) };
                let mut state = at_rest(&s, ms);
                state.header.stamp_ns = now;
                state.object.orientation = telehand_intent::quaternion_xyzw(
                    &(exp_so3(&Vector3::new(0.0, 0.0, object)) * s.reference.rotation),
                );
                assert!(s.on_plant_state(&state, now));
                s.tick(now).unwrap();
            }
            s.response_lag.axis_lag_ns().z * 1e-6
        };
        let present = measure(FeedForwardRate::Present);
        assert!((present - 30.0).abs() < 3.0, "behind the present: {present:.1} ms");
        let goal = measure(FeedForwardRate::Goal);
        assert!(goal > present + 15.0, "behind the goal: {goal:.1} ms, behind the present {present:.1} ms");
    }

    /// On the Rust plant the object follows a goal turning at 0.5 rad/s
    /// about z within 30 ms with the product's controller (feed-forward,
    /// 100 Hz, the joints' friction fed forward; measured here: 10 ms),
    /// where the paper's 20 Hz loop without either trails by 274 ms; the
    /// slave's own online measurement of its lag agrees.
    #[test]
    fn the_object_follows_a_moving_goal_with_little_lag() {
        let run = |paper: bool| -> (f64, f64) {
            let mut c = Config::default();
            if paper {
                c.slave.resolved_rate_hz = 20.0;
                c.slave.controller.resolved_rate.feed_forward = false;
                c.slave.controller.resolved_rate.eta = 4.0;
                c.slave.controller.resolved_rate.max_angular_speed = 1.0;
                c.slave.controller.resolved_rate.null_space_gain = 0.0;
                c.slave.controller.resolved_rate.lambda_max = 0.01;
                c.slave.controller.resolved_rate.singular_epsilon = 0.01;
                c.slave.controller.impedance.friction_compensation = 0.0;
                c.slave.lag_trim_gain = 0.0;
            }
            let mut s = SlaveStage::new(&c.slave).unwrap();
            let (mut goals, mut objects) = (Vec::new(), Vec::new());
            // 2.5 s: the paper's loop (a first-order lag of 250 ms, and the
            // joints' friction not fed forward) settles within it.
            for ms in 0..2500u64 {
                let now = 1_000 * MS + ms * MS;
                if ms % 10 == 0 {
                    let t = ms as f64 * 1e-3;
                    let theta = 0.5 * (t - 0.3).clamp(0.0, 0.5); // ramp 0 -> 0.25 rad
                    let mut i = Intent { header: Header { seq: ms, stamp_ns: now }, ..Intent::default() };
                    i.theta_predicted = [0.0, 0.0, theta];
                    i.omega = [0.0, 0.0, if (0.3..0.8).contains(&t) { 0.5 } else { 0.0 }];
                    i.estimated = PoseMsg::default();
                    i.predicted = PoseMsg::default();
                    assert!(s.on_intent(&i, now));
                    goals.push((t, theta));
                }
                let (_, state) = s.tick(now).unwrap();
                if let Some(st) = state {
                    objects.push(((st.header.stamp_ns - 1_000 * MS) as f64 * 1e-9, st.object_rotation[2]));
                }
            }
            // gain and lag of the object against the goal (the fit of
            // `teleopd eval`)
            let (tg, g): (Vec<f64>, Vec<f64>) = goals.into_iter().unzip();
            let (to, o): (Vec<f64>, Vec<f64>) = objects.into_iter().unzip();
            let (k, lag_ms, _) = crate::eval::fit_gain_lag(&tg, &g, &to, &o);
            assert!((0.9..1.1).contains(&k), "gain {k} (paper loop: {paper}, lag {lag_ms} ms)");
            (lag_ms * 1e-3, s.response_lag.lag_ns() * 1e-9)
        };
        let (fast, measured) = run(false);
        let (paper, _) = run(true);
        assert!(fast.abs() <= 0.030, "product controller lags {fast} s");
        assert!(paper > 0.150, "the paper's loop lags {paper} s");
        // measured online in [0, 200] ms: a lead reads as no lag
        assert!((measured - fast.max(0.0)).abs() < 0.015, "measured online {measured} s vs {fast} s");
    }

    /// `slave.goal_reach_rad`: an operator who turns 0.5 rad about z, past
    /// a reach of 0.3, leaves the goal at 0.3 with no rate fed outward, and
    /// the object comes to rest there (without a reach it turns the whole
    /// 0.5); turning back, the goal follows from inside the reach at once.
    #[test]
    fn the_goal_stops_at_the_grasps_reach() {
        let run = |reach: f64| -> (f64, f64, f64, u64) {
            let mut c = Config::default();
            c.slave.goal_reach_rad = [0.0, 0.0, reach];
            let mut s = SlaveStage::new(&c.slave).unwrap();
            let (mut highest, mut object, mut back) = (0.0f64, 0.0, 0.0);
            for ms in 0..2500u64 {
                let now = 1_000 * MS + ms * MS;
                let t = ms as f64 * 1e-3;
                if ms % 10 == 0 {
                    // up at 0.5 rad/s to 0.5 rad, held, and back down at 1.5 s
                    let (theta, omega) = match t {
                        t if t < 0.1 => (0.0, 0.0),
                        t if t < 1.1 => (0.5 * (t - 0.1), 0.5),
                        t if t < 1.5 => (0.5, 0.0),
                        t => ((0.5 - 0.5 * (t - 1.5)).max(0.2), if t < 2.1 { -0.5 } else { 0.0 }),
                    };
                    let mut i = moving_intent(now);
                    i.header.seq = ms;
                    i.horizon_len = 0;
                    i.theta = [0.0, 0.0, theta];
                    i.theta_predicted = [0.0, 0.0, theta];
                    i.omega = [0.0, 0.0, omega];
                    assert!(s.on_intent(&i, now));
                }
                let (_, state) = s.tick(now).unwrap();
                highest = highest.max(s.goal_theta()[2]);
                if let Some(st) = state {
                    if (1.4..1.5).contains(&t) {
                        object = st.object_rotation[2];
                    }
                    if t >= 2.4 {
                        back = st.object_rotation[2];
                    }
                }
            }
            (highest, object, back, s.held_at_reach)
        };
        let (free_goal, free, _, none) = run(0.0);
        assert_eq!(none, 0);
        assert!(
            (free_goal - 0.5).abs() < 1e-9 && (free - 0.5).abs() < 0.02,
            "no reach: goal {free_goal}, object {free}"
        );
        let (goal, held, back, at_reach) = run(0.3);
        // from 0.7 s (θ reaches 0.3) to 1.9 s (back under it): about 120 intents
        assert!((115..=125).contains(&at_reach), "{at_reach} intents held at the reach");
        assert!(goal <= 0.3 + 1e-12, "the goal went to {goal} past the reach");
        assert!((held - 0.3).abs() < 0.01, "the object rests at {held}, not at the reach");
        assert!((back - 0.2).abs() < 0.02, "turned back to 0.2, the object is at {back}");
    }

    /// Predictions revised by every intent: each intent's trajectory turns
    /// at half the rate its estimates do, so the goal taken from the latest
    /// one moves at the operator's rate, twice any trajectory's slope. Fed
    /// forward, that slope leaves half the rate to the error feedback and
    /// the object trails further; the applied goals' own slope
    /// (`slave.goal_rate_window_ms`) follows them as closely as it follows
    /// trajectories that are never revised (slope and rate the same).
    #[test]
    fn the_goals_own_rate_is_fed_forward_not_a_revised_trajectorys_slope() {
        let omega = 0.5;
        let run = |window_ms: f64, hedge: f64| -> f64 {
            let mut c = Config::default();
            c.slave.goal_rate_window_ms = window_ms;
            let mut s = SlaveStage::new(&c.slave).unwrap();
            let (mut goals, mut objects) = (Vec::new(), Vec::new());
            for ms in 0..1500u64 {
                let now = 1_000 * MS + ms * MS;
                let t = ms as f64 * 1e-3;
                if ms % 10 == 0 {
                    let theta = omega * (t - 0.3).clamp(0.0, 0.8);
                    let moving = (0.3..1.1).contains(&t);
                    let mut i = moving_intent(now);
                    i.header.seq = ms;
                    i.theta = [0.0, 0.0, theta];
                    for k in 1..=10 {
                        let ahead = if moving { hedge * omega * k as f64 * 0.01 } else { 0.0 };
                        i.horizon[k - 1] = [0.0, 0.0, theta + ahead];
                    }
                    assert!(s.on_intent(&i, now));
                }
                let (_, state) = s.tick(now).unwrap();
                goals.push((t, s.goal_theta()[2]));
                if let Some(st) = state {
                    objects.push(((st.header.stamp_ns - 1_000 * MS) as f64 * 1e-9, st.object_rotation[2]));
                }
            }
            let (tg, g): (Vec<f64>, Vec<f64>) = goals.into_iter().unzip();
            let (to, o): (Vec<f64>, Vec<f64>) = objects.into_iter().unzip();
            let (k, lag_ms, _) = crate::eval::fit_gain_lag(&tg, &g, &to, &o);
            assert!((0.9..1.1).contains(&k), "gain {k} (window {window_ms} ms, hedge {hedge}, lag {lag_ms} ms)");
            lag_ms * 1e-3
        };
        let (exact, slope, measured) = (run(0.0, 1.0), run(0.0, 0.5), run(10.0, 0.5));
        assert!(slope - exact > 0.005, "revised trajectories' slope: lag {slope} s, never revised {exact} s");
        assert!((measured - exact).abs() < 0.004, "the goals' own rate: lag {measured} s, never revised {exact} s");
    }
}
