//! The slave stage's logic: intents in, the controller (Algorithm 1 and
//! impedance) on the Rust hand plant, hand state and commands out.

use anyhow::{Context, Result};
use nalgebra::Vector3;
use telehand_controller::{
    ControllerConfig, Grasp, HandController, HandPlant, ObjectModel, ObjectShape, PlantConfig, WatchdogState,
};
use telehand_kinematics::Model;
use telehand_kinematics::spatial::{Se3, log_so3};
use telehand_msgs::{HAND_JOINTS, HandCommand, HandMode, HandState, Header, Intent, PoseMsg};

use crate::clock::Window;
use crate::config::Config;

/// Robot-side pipeline on the simulated hand.
pub struct SlaveStage {
    ctrl: HandController,
    plant: HandPlant,
    reference: Se3,
    plant_dt: f64,
    state_period_ns: u64,
    next_state_ns: u64,
    start_ns: Option<u64>,
    last_intent_seq: Option<u64>,
    last_intent_stamp: u64,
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
}

/// The object the Rust plant holds.
pub fn object_model(shape: &str, size: f64) -> ObjectModel {
    let shape = match shape {
        "cylinder" => ObjectShape::Cylinder { radius: size / 2.0, height: size },
        "sphere" => ObjectShape::Sphere { radius: size / 2.0 },
        _ => ObjectShape::Cube { side: size },
    };
    ObjectModel::new(shape, 0.05, ObjectModel::friction_for("plastic"))
}

impl SlaveStage {
    /// The stage for a configuration.
    pub fn new(config: &Config) -> Result<Self> {
        let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/allegro_hand_right.urdf");
        let model = Model::from_urdf_file(urdf).context("hand model")?;
        let grasp = Grasp::tripod(&model, object_model(&config.slave.shape, config.slave.size_m)).context("grasp")?;
        let plant = HandPlant::with_grasp(model.clone(), &grasp, PlantConfig::default()).context("hand plant")?;
        let mut cc = ControllerConfig::default();
        cc.resolved_rate.rate_hz = config.slave.resolved_rate_hz;
        cc.impedance.rate_hz = config.slave.impedance_hz;
        cc.watchdog.timeout = config.slave.goal_timeout_ms * 1e-3;
        let ctrl = HandController::new(model, grasp, cc).context("controller")?;
        let reference = plant.object_pose().context("the grasp has no object pose")?;
        Ok(Self {
            ctrl,
            plant,
            reference,
            plant_dt: 1.0 / config.slave.plant_hz,
            state_period_ns: (1e9 / config.slave.state_rate_hz) as u64,
            next_state_ns: 0,
            start_ns: None,
            last_intent_seq: None,
            last_intent_stamp: 0,
            state_seq: 0,
            command_seq: 0,
            rejected: 0,
            applied: 0,
            latency_ms: Window::new(1000),
            goal_error: Window::new(1000),
        })
    }

    fn seconds(&mut self, now: u64) -> f64 {
        let start = *self.start_ns.get_or_insert(now);
        (now.saturating_sub(start)) as f64 * 1e-9
    }

    /// An intent arrived at `now`. Applied only if newer than every intent
    /// applied so far (the link may reorder or duplicate) and finite.
    pub fn on_intent(&mut self, intent: &Intent, now: u64) -> bool {
        if intent.validate().is_err() || self.last_intent_seq.is_some_and(|s| intent.header.seq <= s) {
            self.rejected += 1;
            return false;
        }
        let q = intent.predicted.orientation;
        let rot = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]));
        let goal =
            Se3::new(rot.to_rotation_matrix().into_inner() * self.reference.rotation, self.reference.translation);
        let t = self.seconds(now);
        if !self.ctrl.set_goal(&goal, t) {
            self.rejected += 1;
            return false;
        }
        self.last_intent_seq = Some(intent.header.seq);
        self.last_intent_stamp = intent.header.stamp_ns;
        self.applied += 1;
        if now >= intent.header.stamp_ns {
            self.latency_ms.push((now - intent.header.stamp_ns) as f64 * 1e-6);
        }
        true
    }

    /// Advances the controller and plant by one plant period at `now`;
    /// returns the command and, when due, the hand state to publish.
    pub fn tick(&mut self, now: u64) -> Result<(HandCommand, Option<HandState>)> {
        let t = self.seconds(now);
        let pose = self.plant.object_pose().context("object pose lost")?;
        let tau: [f64; HAND_JOINTS] =
            self.ctrl.step(t, self.plant.q(), self.plant.v(), &pose)?.try_into().context("torque size")?;
        self.plant.step(&tau, self.plant_dt)?;
        let out = self.ctrl.resolved_rate_output();
        self.goal_error.push(out.orientation_error_body.norm());
        let mode = match self.ctrl.watchdog_state() {
            WatchdogState::Tracking => HandMode::Track,
            _ if self.last_intent_seq.is_none() => HandMode::Idle,
            _ => HandMode::Hold,
        };
        let mut command = HandCommand {
            header: Header { seq: self.command_seq, stamp_ns: now },
            intent_seq: self.last_intent_seq.unwrap_or(0),
            tau,
            mode: mode as u32,
            ..HandCommand::default()
        };
        command.q_des.copy_from_slice(self.ctrl.q_des());
        command.qd_des.copy_from_slice(&out.qd_des);
        self.command_seq += 1;
        let state = if now >= self.next_state_ns {
            self.next_state_ns = now + self.state_period_ns;
            Some(self.state(now)?)
        } else {
            None
        };
        Ok((command, state))
    }

    fn state(&mut self, now: u64) -> Result<HandState> {
        let pose = self.plant.object_pose().context("object pose lost")?;
        let rotation: Vector3<f64> = log_so3(&(pose.rotation * self.reference.rotation.transpose()));
        let mut s = HandState {
            header: Header { seq: self.state_seq, stamp_ns: now },
            intent_seq: self.last_intent_seq.unwrap_or(0),
            object: PoseMsg {
                position: pose.translation.into(),
                orientation: telehand_intent::quaternion_xyzw(&pose.rotation),
            },
            object_rotation: rotation.into(),
            intent_stamp_ns: self.last_intent_stamp,
            ..HandState::default()
        };
        s.q.copy_from_slice(self.plant.q());
        s.qd.copy_from_slice(self.plant.v());
        s.tau.copy_from_slice(self.plant.applied_torque());
        self.state_seq += 1;
        Ok(s)
    }
}
