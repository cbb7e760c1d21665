//! `[slave]`: the robot site (controller, plant or hardware).

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use telehand_controller::ControllerConfig;
use telehand_glove::Shape;

use super::check;

/// `slave.plant`: where the hand's measured state comes from.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum PlantKind {
    /// The slave integrates its own hand plant.
    Rust,
    /// A plant process (stage `plant`, or a hardware driver) applies the
    /// commands and publishes the measured state on `telehand/plant/state`.
    External,
}

impl PlantKind {
    /// The configuration's name.
    pub fn as_str(self) -> &'static str {
        match self {
            PlantKind::Rust => "rust",
            PlantKind::External => "external",
        }
    }
}

/// `slave.clock`: whether the master's and the slave's clocks agree.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ClockKind {
    /// One host, or hosts kept in step by PTP: each intent's delay is read
    /// from its stamp.
    Shared,
    /// The master's own estimate of the delay is used instead.
    Independent,
}

impl ClockKind {
    /// The configuration's name.
    pub fn as_str(self) -> &'static str {
        match self {
            ClockKind::Shared => "shared",
            ClockKind::Independent => "independent",
        }
    }
}

/// `slave.grasp`: the grasp the slave plans on its object.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum GraspKind {
    /// The controller's default tripod for every shape.
    Tripod,
    /// The grasp planned for the shape
    /// (`telehand_controller::GraspSpec::for_shape`): a wide tripod on a
    /// cube, the round-object tripod on a sphere or cylinder; for soft,
    /// slipping contacts (MuJoCo's, a real hand's).
    ByShape,
}

impl GraspKind {
    /// The configuration's name.
    pub fn as_str(self) -> &'static str {
        match self {
            GraspKind::Tripod => "tripod",
            GraspKind::ByShape => "by-shape",
        }
    }
}

/// `slave.feed_forward_rate`: where along a predicted trajectory the slave
/// reads the rate it feeds the controller forward.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum FeedForwardRate {
    /// The trajectory's slope at the goal's own sample (the intent's delay
    /// plus the robot's lag and the trim ahead of its glove sample).
    #[default]
    Goal,
    /// The trajectory's slope at the present (the intent's delay, plus the
    /// trim, ahead of its glove sample): the rate the operator is predicted
    /// to turn at now. A predictor trained on squared error hedges more the
    /// further it looks, so the slope at the goal's sample falls short of
    /// the operator's rate while the turn lasts; the robot then trails its
    /// goal by more than its own lag, and the lag it measures behind the
    /// goal (and the lookahead it chooses from it) grows with the
    /// shortfall. With this rate the robot's lag is measured behind the
    /// trajectory at the present, which drives the object.
    Present,
}

/// `[slave]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SlaveConfig {
    /// Resolved-rate loop (Hz).
    pub resolved_rate_hz: f64,
    /// Impedance loop (Hz).
    pub impedance_hz: f64,
    /// Plant integration (Hz).
    pub plant_hz: f64,
    /// Hand-state publication (Hz).
    pub state_rate_hz: f64,
    /// Goal freshness timeout (ms).
    pub goal_timeout_ms: f64,
    /// Held object shape.
    pub shape: Shape,
    /// Held object size (m).
    pub size_m: f64,
    /// The robot hand's URDF (see [`super::Resource::open`] for how a path
    /// is found).
    #[serde(default = "default_hand_urdf")]
    pub urdf: String,
    /// "rust": the slave integrates its own hand plant; "external": a plant
    /// process (stage `plant`, or a hardware driver) applies the commands
    /// and publishes the measured state on `telehand/plant/state`.
    #[serde(default = "default_plant")]
    pub plant: PlantKind,
    /// External plant: a measured state older than this is stale; the
    /// slave then commands zero torque and counts it (ms).
    #[serde(default = "default_plant_timeout_ms")]
    pub plant_timeout_ms: f64,
    /// The grasp is planned on the object shrunk by this much (m): the
    /// fingertips then sit this far inside the real surface and the
    /// impedance squeezes the object (a preload; 0 for the Rust plant,
    /// whose contacts stick).
    #[serde(default)]
    pub grasp_inset_m: f64,
    /// "tripod": the controller's default tripod for every shape;
    /// "by-shape": the grasp planned for the shape (a wide tripod on a
    /// cube, the round-object tripod on a sphere or cylinder).
    #[serde(default = "default_grasp")]
    pub grasp: GraspKind,
    /// The robot's response lag (goal, or with the present's rate the
    /// trajectory at the present, to object) that the delay
    /// compensation assumes on each axis until the slave has fitted its own
    /// (`pipeline::ResponseLag`), ms.
    #[serde(default = "default_response_lag_ms")]
    pub response_lag_ms: f64,
    /// The operator's view closed at the robot (`pipeline::TrackingTrim`,
    /// shared clock only): every 250 ms the extra reach along the predicted
    /// trajectory moves this share of the way to the one that would have
    /// cancelled the object's measured lag behind the operator's intent, in
    /// [0, 1]; 0 (the default, and config/teleopd.toml's) reaches only the
    /// intent's delay plus the robot's own lag (config/teleopd-mujoco.toml:
    /// 0.5).
    #[serde(default = "default_lag_trim_gain")]
    pub lag_trim_gain: f64,
    /// The span over which the trim measures that lag (ms): long enough to
    /// hold more than one turn and its stop, over which a lag and an offset
    /// no longer read the same.
    #[serde(default = "default_lag_trim_window_ms")]
    pub lag_trim_window_ms: f64,
    /// The trim's bound either way (ms): where a further reach does not
    /// cancel the lag (a hand that cannot turn its object sooner), the trim
    /// stops here (an anti-windup). The default, 200 ms, is wide: on MuJoCo
    /// the trim wound up to it, and config/teleopd-mujoco.toml sets 50.
    #[serde(default = "default_lag_trim_max_ms")]
    pub lag_trim_max_ms: f64,
    /// The rate fed forward to the controller along a predicted trajectory:
    /// the least-squares slope of the goals the slave applied over this
    /// window (ms, `pipeline::GoalRate`), which moves with each intent's
    /// revision of the prediction, not only along the latest trajectory; 0:
    /// the trajectory's slope at the goal's sample. Without a trajectory
    /// (hold), the intent's own rate either way.
    #[serde(default)]
    pub goal_rate_window_ms: f64,
    /// Where the rate fed forward is read along a predicted trajectory when
    /// `goal_rate_window_ms` is 0 (or its window is not yet half full):
    /// "goal", the trajectory's slope at the goal's sample; "present", its
    /// slope at the present, the intent's own delay ahead (see
    /// [`FeedForwardRate`]). The goal itself is the sample the intent's
    /// delay plus the robot's lag and the trim ahead either way.
    #[serde(default)]
    pub feed_forward_rate: FeedForwardRate,
    /// The grasp's reach: the largest goal rotation the slave applies about
    /// each palm axis x, y, z (rad, the goal's rotation-vector components
    /// from the grasp's reference pose; 0: no limit). Past its reach a hand
    /// loses a contact and drops the object; a goal held at the reach stops
    /// the object there instead, and the rate fed forward outward stops with
    /// it, so the hand follows as far as it can and keeps the object.
    #[serde(default)]
    pub goal_reach_rad: [f64; 3],
    /// "shared": the master's and slave's clocks agree (one host, or PTP),
    /// so each intent's delay is read from its stamp; "independent": from
    /// the master's own estimate.
    #[serde(default = "default_clock")]
    pub clock: ClockKind,
    /// Safe start on an external plant (a real hand): the slave commands
    /// nothing while any measured joint is further than this from where the
    /// controller would start (rad); it reports the joint and waits.
    #[serde(default = "default_start_max_error_rad")]
    pub start_max_error_rad: f64,
    /// Safe start: once accepted, the impedance reference ramps from the
    /// measured pose to the controller's over this long (s).
    #[serde(default = "default_start_ramp_s")]
    pub start_ramp_s: f64,
    /// Haptic feedback: fingertip normal forces under this (N) give none.
    #[serde(default = "default_feedback_deadband_n")]
    pub feedback_deadband_n: f64,
    /// Haptic feedback: at this normal force (N) and above, full feedback.
    #[serde(default = "default_feedback_full_scale_n")]
    pub feedback_full_scale_n: f64,
    /// Controller settings (`[slave.controller]`, the sections of
    /// `telehand_controller::ControllerConfig`, each key optional); the
    /// rates and the goal timeout above take precedence.
    #[serde(default)]
    pub controller: ControllerConfig,
}

fn default_grasp() -> GraspKind {
    GraspKind::Tripod
}

fn default_response_lag_ms() -> f64 {
    20.0
}

fn default_lag_trim_gain() -> f64 {
    0.0
}

fn default_lag_trim_window_ms() -> f64 {
    3000.0
}

fn default_lag_trim_max_ms() -> f64 {
    crate::pipeline::DEFAULT_MAX_TRIM_NS * 1e-6
}

fn default_clock() -> ClockKind {
    ClockKind::Shared
}

fn default_hand_urdf() -> String {
    super::resource::HAND_URDF_NAME.into()
}

fn default_plant() -> PlantKind {
    PlantKind::Rust
}

fn default_plant_timeout_ms() -> f64 {
    50.0
}

fn default_start_max_error_rad() -> f64 {
    0.8
}

fn default_start_ramp_s() -> f64 {
    1.0
}

fn default_feedback_deadband_n() -> f64 {
    0.1
}

fn default_feedback_full_scale_n() -> f64 {
    3.0
}

impl SlaveConfig {
    /// Checks ranges; errors name the key (`slave.…`).
    pub fn validate(&self) -> Result<()> {
        check::positive("slave.resolved_rate_hz", self.resolved_rate_hz)?;
        check::positive("slave.impedance_hz", self.impedance_hz)?;
        check::positive("slave.plant_hz", self.plant_hz)?;
        check::positive("slave.state_rate_hz", self.state_rate_hz)?;
        if self.impedance_hz > self.plant_hz {
            bail!("slave.impedance_hz: must be at most slave.plant_hz ({}), got {}", self.plant_hz, self.impedance_hz);
        }
        if self.resolved_rate_hz > self.impedance_hz {
            bail!(
                "slave.resolved_rate_hz: must be at most slave.impedance_hz ({}), got {}",
                self.impedance_hz,
                self.resolved_rate_hz
            );
        }
        if self.state_rate_hz > self.plant_hz {
            bail!(
                "slave.state_rate_hz: must be at most slave.plant_hz ({}), got {}",
                self.plant_hz,
                self.state_rate_hz
            );
        }
        check::positive("slave.goal_timeout_ms", self.goal_timeout_ms)?;
        check::positive("slave.size_m", self.size_m)?;
        if self.urdf.is_empty() {
            bail!("slave.urdf: must name the hand's URDF, got \"\"");
        }
        check::positive("slave.plant_timeout_ms", self.plant_timeout_ms)?;
        check::non_negative("slave.response_lag_ms", self.response_lag_ms)?;
        check::probability("slave.lag_trim_gain", self.lag_trim_gain)?;
        check::non_negative("slave.lag_trim_max_ms", self.lag_trim_max_ms)?;
        // The trim refits every 250 ms over at least half its window.
        if !(self.lag_trim_window_ms.is_finite() && self.lag_trim_window_ms >= 500.0) {
            bail!("slave.lag_trim_window_ms: must be at least 500 ms, got {}", self.lag_trim_window_ms);
        }
        check::non_negative("slave.goal_rate_window_ms", self.goal_rate_window_ms)?;
        for (i, r) in self.goal_reach_rad.iter().enumerate() {
            check::non_negative(&format!("slave.goal_reach_rad[{i}]"), *r)?;
        }
        if !(self.grasp_inset_m.is_finite() && (0.0..0.01).contains(&self.grasp_inset_m)) {
            bail!("slave.grasp_inset_m: must be in [0, 0.01) m, got {}", self.grasp_inset_m);
        }
        if self.size_m <= 2.0 * self.grasp_inset_m {
            bail!(
                "slave.grasp_inset_m: the object (slave.size_m = {}) must be more than twice the inset, got {}",
                self.size_m,
                self.grasp_inset_m
            );
        }
        check::positive("slave.start_max_error_rad", self.start_max_error_rad)?;
        check::positive("slave.start_ramp_s", self.start_ramp_s)?;
        check::non_negative("slave.feedback_deadband_n", self.feedback_deadband_n)?;
        if !(self.feedback_full_scale_n.is_finite() && self.feedback_full_scale_n > self.feedback_deadband_n) {
            bail!(
                "slave.feedback_full_scale_n: must be above slave.feedback_deadband_n ({}), got {}",
                self.feedback_deadband_n,
                self.feedback_full_scale_n
            );
        }
        check_controller(&self.controller)?;
        // The library's own check, after the key-by-key one above (which
        // names the key; this one backs it).
        self.controller.validate().map_err(|e| anyhow::anyhow!("slave.controller: {e}"))
    }
}

/// `[slave.controller]` key by key (the rates and the watchdog timeout are
/// set from `slave.*` and checked there).
fn check_controller(c: &ControllerConfig) -> Result<()> {
    let rr = &c.resolved_rate;
    let key = |k: &str| format!("slave.controller.resolved_rate.{k}");
    check::positive(&key("eta"), rr.eta)?;
    check::positive(&key("max_angular_speed"), rr.max_angular_speed)?;
    check::positive(&key("max_linear_speed"), rr.max_linear_speed)?;
    check::positive(&key("lambda_max"), rr.lambda_max)?;
    check::positive(&key("singular_epsilon"), rr.singular_epsilon)?;
    check::fraction(&key("velocity_fraction"), rr.velocity_fraction)?;
    check::non_negative(&key("position_margin"), rr.position_margin)?;
    check::non_negative(&key("null_space_gain"), rr.null_space_gain)?;
    check::non_negative(&key("slip_compensation_s"), rr.slip_compensation_s)?;
    check::non_negative(&key("sphere_max_angular_speed"), rr.sphere_max_angular_speed)?;
    for (name, headroom) in
        [("slip_speed_headroom", rr.slip_speed_headroom), ("sphere_slip_speed_headroom", rr.sphere_slip_speed_headroom)]
    {
        if !(headroom.is_finite() && headroom >= 1.0) {
            bail!("{}: must be >= 1 (times max_angular_speed), got {headroom}", key(name));
        }
    }
    let imp = &c.impedance;
    for (i, (k, d)) in imp.stiffness.iter().zip(&imp.damping).enumerate() {
        check::non_negative(&format!("slave.controller.impedance.stiffness[{i}]"), *k)?;
        check::non_negative(&format!("slave.controller.impedance.damping[{i}]"), *d)?;
    }
    check::fraction("slave.controller.impedance.effort_fraction", imp.effort_fraction)?;
    let g = &c.grasp_force;
    check::non_negative("slave.controller.grasp_force.min_normal_force", g.min_normal_force)?;
    check::fraction("slave.controller.grasp_force.torque_fraction", g.torque_fraction)?;
    check::positive_count("slave.controller.grasp_force.max_iterations", u64::from(g.max_iterations))?;
    if !(g.tolerance.is_finite() && g.tolerance > 0.0 && g.tolerance < 1e-2) {
        bail!("slave.controller.grasp_force.tolerance: must be in (0, 0.01), got {}", g.tolerance);
    }
    let w = &c.watchdog;
    check::probability("slave.controller.watchdog.safe_grip", w.safe_grip)?;
    check::non_negative("slave.controller.watchdog.ramp_time", w.ramp_time)?;
    Ok(())
}
