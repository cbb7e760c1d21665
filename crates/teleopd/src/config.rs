//! The daemon's configuration: one TOML file with an embedded default.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

/// The embedded default (config/teleopd.toml).
pub const DEFAULT_TOML: &str = include_str!("../../../config/teleopd.toml");

/// The robot hand's description: the controller's model and the names
/// `bridge.hand_joints` maps.
pub const HAND_URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/allegro_hand_right.urdf");

/// The hand URDF's movable joints in q order (read once).
pub fn hand_urdf_joint_names() -> Result<&'static [String]> {
    static NAMES: std::sync::OnceLock<std::result::Result<Vec<String>, String>> = std::sync::OnceLock::new();
    let names = NAMES.get_or_init(|| {
        telehand_kinematics::Model::from_urdf_file(HAND_URDF)
            .map(|m| m.joint_names().map(String::from).collect())
            .map_err(|e| format!("{HAND_URDF}: {e}"))
    });
    names.as_deref().map_err(|e| anyhow::anyhow!("{e}"))
}

/// Everything `teleopd` reads.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Supervisor settings.
    pub run: RunConfig,
    /// Operator site.
    pub master: MasterConfig,
    /// Channel model.
    pub link: LinkConfig,
    /// Robot site.
    pub slave: SlaveConfig,
    /// ROS 2 bridge (optional section; off by default).
    #[serde(default)]
    pub bridge: crate::bridge::BridgeConfig,
    /// DDS participant and the transport of the master→slave hops
    /// (optional section; iceoryx2 by default).
    #[serde(default)]
    pub dds: crate::bridge::DdsConfig,
    /// The external plant process (optional section).
    #[serde(default)]
    pub plant: PlantProcessConfig,
}

/// `[plant]`: how the supervisor starts the external plant (the stage
/// `plant`), used with `slave.plant = "external"`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantProcessConfig {
    /// The command line; the supervisor appends `--config <file>`.
    pub command: Vec<String>,
}

impl Default for PlantProcessConfig {
    fn default() -> Self {
        Self { command: ["python3", "-m", "telehand.sim.plant"].map(String::from).to_vec() }
    }
}

/// `[run]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// Run length (s); 0 = until a signal.
    pub duration_s: f64,
    /// Seed of the operator and the link.
    pub seed: u64,
    /// Stages to start.
    pub stages: Vec<Stage>,
    /// Output folder.
    pub out_dir: String,
    /// Heartbeat timeout (ms).
    pub heartbeat_timeout_ms: u64,
    /// Start-up handshake timeout (ms).
    pub handshake_timeout_ms: u64,
    /// Shared-memory namespace of this daemon's services.
    pub ipc_namespace: String,
    /// How the event-driven stages (link, slave) wait for samples.
    #[serde(default)]
    pub wait: crate::transport::WaitMode,
}

/// A stage process.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, Hash)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    /// Glove, estimator, predictor.
    Master,
    /// Channel model.
    Link,
    /// Controller and plant.
    Slave,
    /// MCAP recorder.
    Record,
    /// ROS 2 bridge.
    Bridge,
    /// External plant (`[plant] command`, the MuJoCo hand by default).
    Plant,
}

impl Stage {
    /// The subcommand name.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Master => "master",
            Stage::Link => "link",
            Stage::Slave => "slave",
            Stage::Record => "record",
            Stage::Bridge => "bridge",
            Stage::Plant => "plant",
        }
    }

    /// The wire id.
    pub fn id(self) -> telehand_msgs::StageId {
        match self {
            Stage::Master => telehand_msgs::StageId::Master,
            Stage::Link => telehand_msgs::StageId::Link,
            Stage::Slave => telehand_msgs::StageId::Slave,
            Stage::Record => telehand_msgs::StageId::Record,
            Stage::Bridge => telehand_msgs::StageId::Bridge,
            Stage::Plant => telehand_msgs::StageId::Plant,
        }
    }
}

/// One rotation task of the synthetic operator.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TaskConfig {
    /// "x", "y" or "z".
    pub axis: String,
    /// "cube", "cylinder" or "sphere".
    pub shape: String,
    /// Object size (m).
    pub size_m: f64,
    /// Task length (s).
    pub duration_s: f64,
}

/// `[master]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MasterConfig {
    /// Glove rate (Hz).
    pub glove_rate_hz: f64,
    /// Operator profile name.
    pub operator: String,
    /// Tasks in order.
    pub tasks: Vec<TaskConfig>,
    /// "paper" or "so3".
    pub integration: String,
    /// Intent estimator: "glove" (the operator's grasp measured by the
    /// glove) or "paper" (the hand's reference grasp).
    pub estimator: String,
    /// Operator calibration file ("" = none).
    pub calibration: String,
    /// Predictor kind.
    pub predictor: String,
    /// Model weights.
    pub model: String,
    /// "auto" or a number of samples.
    pub lookahead: toml::Value,
    /// Robot response lag for the automatic lookahead (ms).
    pub response_lag_ms: f64,
    /// The goal's angular velocity sent with each intent (`Intent::omega`,
    /// which the slave feeds forward without a predicted trajectory) is the
    /// least-squares slope of θ over this window (ms): the per-sample ω is
    /// the encoders' noise differentiated.
    #[serde(default = "default_rate_window_ms")]
    pub rate_window_ms: f64,
    /// Cap on the lookahead (samples).
    pub max_lookahead: usize,
    /// Where glove samples come from.
    #[serde(default)]
    pub glove_source: GloveSourceKind,
    /// `glove_source = "udp"`: the address the master binds for the glove's
    /// datagrams (docs/glove-udp.md), "HOST:PORT".
    #[serde(default = "default_udp_bind")]
    pub udp_bind: String,
    /// `glove_source = "udp"`: a datagram whose transit took this much
    /// longer than the fastest seen is stale and dropped (ms).
    #[serde(default = "default_glove_max_age_ms")]
    pub glove_max_age_ms: f64,
    /// Haptic feedback rendering rate (Hz): UDP datagrams, the ROS 2 topic,
    /// the recording.
    #[serde(default = "default_feedback_rate_hz")]
    pub feedback_rate_hz: f64,
    /// Feedback from a hand state older than this on arrival is zeroed (ms).
    #[serde(default = "default_feedback_hold_ms")]
    pub feedback_hold_ms: f64,
    /// Where the feedback datagrams go (docs/haptics.md), "HOST:PORT"; empty: none.
    #[serde(default)]
    pub feedback_udp: String,
}

/// `master.glove_source`.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum GloveSourceKind {
    /// The synthetic operator running `master.tasks`.
    #[default]
    Synthetic,
    /// A glove with a ROS 2 driver: `sensor_msgs/JointState` on `bridge.glove_topic`.
    Ros,
    /// A glove SDK sending UDP datagrams to `master.udp_bind`.
    Udp,
}

fn default_udp_bind() -> String {
    "127.0.0.1:27015".into()
}

fn default_glove_max_age_ms() -> f64 {
    50.0
}

fn default_feedback_rate_hz() -> f64 {
    50.0
}

fn default_feedback_hold_ms() -> f64 {
    100.0
}

fn default_feedback_deadband_n() -> f64 {
    0.1
}

fn default_feedback_full_scale_n() -> f64 {
    3.0
}

/// `[link]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LinkConfig {
    /// Profile operator → robot.
    pub to_robot: String,
    /// Profile robot → operator.
    pub to_operator: String,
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
    pub shape: String,
    /// Held object size (m).
    pub size_m: f64,
    /// The robot hand's URDF (see [`resolve_path`] for a relative path).
    #[serde(default = "default_hand_urdf")]
    pub urdf: String,
    /// "rust": the slave integrates its own hand plant; "external": a plant
    /// process (stage `plant`, or a hardware driver) applies the commands
    /// and publishes the measured state on `telehand/plant/state`.
    #[serde(default = "default_plant")]
    pub plant: String,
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
    /// "shared": the master's and slave's clocks agree (one host, or PTP),
    /// so each intent's delay is read from its stamp; "independent": from
    /// the master's own estimate.
    #[serde(default = "default_clock")]
    pub clock: String,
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
    pub controller: telehand_controller::ControllerConfig,
}

fn default_clock() -> String {
    "shared".into()
}

fn default_hand_urdf() -> String {
    "urdf/allegro_hand_right.urdf".into()
}

/// A relative path (of a model, a URDF) is taken from the working
/// directory, or else from the source tree's root, so tests and installed
/// binaries find `models/` and `urdf/`; an absolute path as it is.
pub fn resolve_path(path: &str) -> std::path::PathBuf {
    let p = std::path::PathBuf::from(path);
    if p.is_absolute() || p.exists() {
        return p;
    }
    let in_tree = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(&p);
    if in_tree.exists() { in_tree } else { p }
}

fn default_plant() -> String {
    "rust".into()
}

fn default_plant_timeout_ms() -> f64 {
    50.0
}

fn default_rate_window_ms() -> f64 {
    60.0
}

fn default_start_max_error_rad() -> f64 {
    0.8
}

fn default_start_ramp_s() -> f64 {
    1.0
}

/// Merges `overlay` into `base`: tables key by key, anything else replaced.
fn merge(base: &mut toml::Table, overlay: toml::Table) {
    for (k, v) in overlay {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// How the lookahead is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Lookahead {
    /// From the measured delay.
    Auto,
    /// Fixed number of samples.
    Fixed(usize),
}

impl Default for Config {
    fn default() -> Self {
        Config::from_toml_str(DEFAULT_TOML, "<embedded default>").expect("the embedded default configuration is valid")
    }
}

impl Config {
    /// Parses and validates a configuration; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let config: Config = toml::from_str(text).map_err(|e| anyhow::anyhow!("{origin}: {e}"))?;
        config.validate().with_context(|| origin.to_string())?;
        Ok(config)
    }

    /// Reads a configuration file.
    ///
    /// The file overrides the embedded default: it need only hold the keys
    /// it changes (tables merge key by key; a value, array included,
    /// replaces the default's). Unknown keys are still errors.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?;
        Self::from_overlay_str(&text, &path.display().to_string())
    }

    /// A configuration from TOML that overrides the embedded default (see
    /// [`Config::from_file`]); `origin` names it in errors.
    pub fn from_overlay_str(text: &str, origin: &str) -> Result<Self> {
        let overlay: toml::Table = toml::from_str(text).map_err(|e| anyhow::anyhow!("{origin}: {e}"))?;
        let mut merged: toml::Table = toml::from_str(DEFAULT_TOML).expect("the embedded default is valid TOML");
        merge(&mut merged, overlay);
        let config: Config = toml::Value::Table(merged).try_into().map_err(|e| anyhow::anyhow!("{origin}: {e}"))?;
        config.validate().with_context(|| origin.to_string())?;
        Ok(config)
    }

    /// The estimator's contact model (`master.estimator`).
    pub fn contact_model(&self) -> telehand_intent::ContactModel {
        match self.master.estimator.as_str() {
            "paper" => telehand_intent::ContactModel::Paper,
            _ => telehand_intent::ContactModel::Glove,
        }
    }

    /// The operator calibration `master.calibration` names (the file, as
    /// found, and its contents), checked against the glove model and
    /// `master.estimator`; `None` when the key is empty.
    pub fn calibration(&self) -> Result<Option<(PathBuf, telehand_intent::Calibration)>> {
        if self.master.calibration.is_empty() {
            return Ok(None);
        }
        let path = resolve_path(&self.master.calibration);
        let c = telehand_intent::Calibration::from_file(&path)?;
        let glove = telehand_kinematics::Model::from_urdf_str(telehand_intent::GLOVE_URDF)?;
        c.check_matches(&glove.name, self.contact_model(), &path.display().to_string())?;
        Ok(Some((path, c)))
    }

    /// What the recording says of the estimator and the calibration the
    /// master applies (MCAP metadata `telehand.calibration`).
    pub fn calibration_metadata(&self) -> Result<std::collections::BTreeMap<String, String>> {
        let mut m = std::collections::BTreeMap::new();
        m.insert("estimator".to_string(), self.master.estimator.clone());
        m.insert("file".to_string(), self.master.calibration.clone());
        if let Some((path, c)) = self.calibration()? {
            m.insert("path".into(), path.display().to_string());
            m.insert("operator".into(), c.operator.clone());
            m.insert("glove".into(), c.glove.clone());
            m.insert("version".into(), c.version.to_string());
            m.insert("routine".into(), c.routine.clone());
            m.insert("matrix".into(), format!("{:?}", c.fit.matrix));
            m.insert("holds".into(), c.fit.holds.to_string());
            m.insert("residual_rms_rad".into(), format!("{}", c.fit.residual_rms_rad));
        }
        Ok(m)
    }

    /// The lookahead setting.
    pub fn lookahead(&self) -> Result<Lookahead> {
        match &self.master.lookahead {
            toml::Value::String(s) if s == "auto" => Ok(Lookahead::Auto),
            toml::Value::Integer(n) if *n >= 0 => Ok(Lookahead::Fixed(*n as usize)),
            other => bail!("master.lookahead must be \"auto\" or a non-negative integer, not {other}"),
        }
    }

    /// Checks ranges and names.
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &str, v: f64| -> Result<()> {
            if !(v.is_finite() && v > 0.0) {
                bail!("{name} must be a positive number, not {v}");
            }
            Ok(())
        };
        if !(self.run.duration_s.is_finite() && self.run.duration_s >= 0.0) {
            bail!("run.duration_s must be >= 0, not {}", self.run.duration_s);
        }
        if !self.run.ipc_namespace.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            || self.run.ipc_namespace.len() > 32
        {
            bail!("run.ipc_namespace must be at most 32 letters, digits or '_', not {:?}", self.run.ipc_namespace);
        }
        if self.run.stages.is_empty() {
            bail!("run.stages is empty");
        }
        positive("master.glove_rate_hz", self.master.glove_rate_hz)?;
        positive("master.glove_max_age_ms", self.master.glove_max_age_ms)?;
        positive("master.feedback_rate_hz", self.master.feedback_rate_hz)?;
        positive("master.feedback_hold_ms", self.master.feedback_hold_ms)?;
        if !self.master.feedback_udp.is_empty() {
            use std::net::ToSocketAddrs as _;
            let ok = self.master.feedback_udp.to_socket_addrs().map(|mut a| a.next().is_some()).unwrap_or(false);
            if !ok {
                bail!("master.feedback_udp must be \"HOST:PORT\" or empty, not {:?}", self.master.feedback_udp);
            }
        }
        let (dead, full) = (self.slave.feedback_deadband_n, self.slave.feedback_full_scale_n);
        if !(dead.is_finite() && dead >= 0.0 && full.is_finite() && full > dead) {
            bail!("slave.feedback_deadband_n ({dead}) must be >= 0 and below slave.feedback_full_scale_n ({full})");
        }
        if self.master.glove_source == GloveSourceKind::Udp {
            use std::net::ToSocketAddrs as _;
            let ok = self.master.udp_bind.to_socket_addrs().map(|mut a| a.next().is_some()).unwrap_or(false);
            if !ok {
                bail!("master.udp_bind must be \"HOST:PORT\", not {:?}", self.master.udp_bind);
            }
        }
        if !(self.master.response_lag_ms.is_finite() && self.master.response_lag_ms >= 0.0) {
            bail!("master.response_lag_ms must be a number >= 0, not {}", self.master.response_lag_ms);
        }
        positive("master.rate_window_ms", self.master.rate_window_ms)?;
        positive("slave.resolved_rate_hz", self.slave.resolved_rate_hz)?;
        positive("slave.impedance_hz", self.slave.impedance_hz)?;
        positive("slave.plant_hz", self.slave.plant_hz)?;
        positive("slave.state_rate_hz", self.slave.state_rate_hz)?;
        positive("slave.goal_timeout_ms", self.slave.goal_timeout_ms)?;
        positive("slave.size_m", self.slave.size_m)?;
        if self.slave.plant_hz < self.slave.impedance_hz {
            bail!(
                "slave.plant_hz ({}) must be at least slave.impedance_hz ({})",
                self.slave.plant_hz,
                self.slave.impedance_hz
            );
        }
        if self.master.tasks.is_empty() {
            bail!("master.tasks is empty");
        }
        for (i, t) in self.master.tasks.iter().enumerate() {
            if !["x", "y", "z"].contains(&t.axis.as_str()) {
                bail!("master.tasks[{i}].axis must be x, y or z, not {:?}", t.axis);
            }
            check_shape(&format!("master.tasks[{i}].shape"), &t.shape)?;
            positive(&format!("master.tasks[{i}].size_m"), t.size_m)?;
            positive(&format!("master.tasks[{i}].duration_s"), t.duration_s)?;
        }
        check_shape("slave.shape", &self.slave.shape)?;
        if !["rust", "external"].contains(&self.slave.plant.as_str()) {
            bail!("slave.plant must be \"rust\" or \"external\", not {:?}", self.slave.plant);
        }
        positive("slave.plant_timeout_ms", self.slave.plant_timeout_ms)?;
        if !["shared", "independent"].contains(&self.slave.clock.as_str()) {
            bail!("slave.clock must be \"shared\" or \"independent\", not {:?}", self.slave.clock);
        }
        positive("slave.start_max_error_rad", self.slave.start_max_error_rad)?;
        positive("slave.start_ramp_s", self.slave.start_ramp_s)?;
        if !(self.slave.grasp_inset_m.is_finite() && (0.0..0.01).contains(&self.slave.grasp_inset_m)) {
            bail!("slave.grasp_inset_m must be in [0, 0.01) m, not {}", self.slave.grasp_inset_m);
        }
        self.slave.controller.validate().map_err(|e| anyhow::anyhow!("slave.controller: {e}"))?;
        if self.run.stages.contains(&Stage::Plant) && self.slave.plant != "external" {
            bail!("run.stages has \"plant\" but slave.plant is {:?}: set slave.plant = \"external\"", self.slave.plant);
        }
        if self.plant.command.is_empty() {
            bail!("plant.command is empty");
        }
        if !["glove", "paper"].contains(&self.master.estimator.as_str()) {
            bail!("master.estimator must be \"glove\" or \"paper\", not {:?}", self.master.estimator);
        }
        if !self.master.calibration.is_empty() {
            self.calibration().context("master.calibration")?;
        }
        if !["paper", "so3"].contains(&self.master.integration.as_str()) {
            bail!("master.integration must be \"paper\" or \"so3\", not {:?}", self.master.integration);
        }
        const PREDICTORS: [&str; 5] = ["attention-cnn", "lstm", "constant-velocity", "kalman", "hold"];
        if !PREDICTORS.contains(&self.master.predictor.as_str()) {
            bail!("master.predictor must be one of {PREDICTORS:?}, not {:?}", self.master.predictor);
        }
        if telehand_glove::OperatorProfile::by_name(&self.master.operator).is_none() {
            let names: Vec<String> = telehand_glove::OperatorProfile::named().into_iter().map(|p| p.name).collect();
            bail!("master.operator {:?} is not a known profile ({})", self.master.operator, names.join(", "));
        }
        for (key, name) in [("link.to_robot", &self.link.to_robot), ("link.to_operator", &self.link.to_operator)] {
            telehand_link_emulator::Profile::by_name_or_path(name).map_err(|e| anyhow::anyhow!("{key}: {e}"))?;
        }
        self.lookahead()?;
        self.bridge.validate()?;
        self.dds.validate()?;
        Ok(())
    }
}

fn check_shape(key: &str, shape: &str) -> Result<()> {
    if !["cube", "cylinder", "sphere"].contains(&shape) {
        bail!("{key} must be cube, cylinder or sphere, not {shape:?}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_round_trips() {
        let c = Config::default();
        let text = toml::to_string(&c).unwrap();
        assert_eq!(Config::from_toml_str(&text, "x").unwrap(), c);
        assert_eq!(c.lookahead().unwrap(), Lookahead::Auto);
    }

    #[test]
    fn unknown_keys_and_bad_values_are_errors() {
        let bad = DEFAULT_TOML.replace("[link]", "[link]\nfoo = 1");
        let e = Config::from_toml_str(&bad, "cfg.toml").unwrap_err();
        assert!(format!("{e:#}").contains("unknown field `foo`"), "{e:#}");
        assert!(format!("{e:#}").contains("cfg.toml"));
        let bad = DEFAULT_TOML.replace("to_robot = \"5g\"", "to_robot = \"6g\"");
        let e = Config::from_toml_str(&bad, "cfg.toml").unwrap_err();
        assert!(format!("{e:#}").contains("link.to_robot"), "{e:#}");
        let bad = DEFAULT_TOML.replace("glove_rate_hz = 100.0", "glove_rate_hz = -1.0");
        assert!(Config::from_toml_str(&bad, "c").is_err());
        let bad = DEFAULT_TOML.replace("predictor = \"attention-cnn\"", "predictor = \"oracle\"");
        assert!(format!("{:#}", Config::from_toml_str(&bad, "c").unwrap_err()).contains("master.predictor"));
        let bad = DEFAULT_TOML.replace("wait = \"event\"", "wait = \"busy\"");
        let e = format!("{:#}", Config::from_toml_str(&bad, "cfg.toml").unwrap_err());
        assert!(e.contains("unknown variant `busy`") && e.contains("cfg.toml"), "{e}");
        let spin = DEFAULT_TOML.replace("wait = \"event\"", "wait = \"spin\"");
        assert_eq!(Config::from_toml_str(&spin, "c").unwrap().run.wait, crate::transport::WaitMode::Spin);
        assert_eq!(Config::default().run.wait, crate::transport::WaitMode::Event);
    }

    #[test]
    fn a_link_profile_is_a_name_or_a_file() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("measured.toml");
        let lan = telehand_link_emulator::Profile::builtin_toml("lan").unwrap();
        std::fs::write(&good, lan.replace("mean_ms = 0.2", "mean_ms = 7.5")).unwrap();
        let c = DEFAULT_TOML.replace("to_robot = \"5g\"", &format!("to_robot = {:?}", good.display().to_string()));
        let c = Config::from_toml_str(&c, "cfg.toml").unwrap();
        assert!(crate::pipeline::LinkStage::new(&c.link.to_robot, &c.link.to_operator, 1).is_ok());
        // A file that is not a valid profile: the error names the key and the file.
        let bad = dir.path().join("broken.toml");
        std::fs::write(&bad, lan.replace("mean_ms = 0.2", "mean_ms = -1.0")).unwrap();
        let c = DEFAULT_TOML.replace("to_operator = \"5g\"", &format!("to_operator = {:?}", bad.display().to_string()));
        let e = format!("{:#}", Config::from_toml_str(&c, "cfg.toml").unwrap_err());
        assert!(e.contains("link.to_operator") && e.contains("broken.toml"), "{e}");
    }

    #[test]
    fn a_file_overrides_the_default_key_by_key() {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../config/teleopd-mujoco.toml"))
            .expect("the shipped MuJoCo configuration");
        let c = Config::from_overlay_str(&text, "teleopd-mujoco.toml").unwrap();
        let d = Config::default();
        assert_eq!(c.slave.plant, "external");
        assert!(c.run.stages.contains(&Stage::Plant));
        assert_eq!(c.slave.grasp_inset_m, 0.003);
        assert_eq!(c.slave.controller.grasp_force.min_normal_force, 1.5);
        // untouched keys keep the default, inside a changed table too
        let (rr, drr) = (&c.slave.controller.resolved_rate, &d.slave.controller.resolved_rate);
        assert_eq!((rr.eta, rr.max_angular_speed), (4.0, 1.0));
        assert_eq!(
            (rr.feed_forward, rr.lambda_max, rr.position_margin),
            (drr.feed_forward, drr.lambda_max, drr.position_margin)
        );
        assert_eq!(c.slave.controller.watchdog, d.slave.controller.watchdog);
        assert_eq!((c.slave.shape.as_str(), c.run.seed, &c.master), (d.slave.shape.as_str(), d.run.seed, &d.master));
        // and the effective configuration the supervisor writes reads back whole
        let written = toml::to_string(&c).unwrap();
        assert_eq!(Config::from_toml_str(&written, "config.toml").unwrap(), c);
    }

    #[test]
    fn glove_source_and_joint_table_are_checked_at_start_up() {
        let c = Config::from_overlay_str("[master]\nglove_source = \"udp\"\nudp_bind = \"127.0.0.1:4000\"\n", "g.toml");
        assert_eq!(c.unwrap().master.glove_source, GloveSourceKind::Udp);
        let e = format!("{:#}", Config::from_overlay_str("[master]\nglove_source = \"usb\"\n", "g.toml").unwrap_err());
        assert!(e.contains("unknown variant `usb`") && e.contains("g.toml"), "{e}");
        let e = Config::from_overlay_str("[master]\nglove_source = \"udp\"\nudp_bind = \"nowhere\"\n", "g.toml");
        assert!(format!("{:#}", e.unwrap_err()).contains("master.udp_bind"));
        // The thumb's first joint listed twice, joint_13 not at all.
        let mut rows = crate::bridge::HandJointRow::wonik_v4();
        rows[1].urdf = "joint_12".into();
        let table: Vec<String> = rows
            .iter()
            .map(|r| format!("{{ urdf = {:?}, driver = {:?}, command_index = {} }}", r.urdf, r.driver, r.command_index))
            .collect();
        let text = format!("[bridge]\nhand_joints = [{}]\n", table.join(", "));
        let e = format!("{:#}", Config::from_overlay_str(&text, "hand.toml").unwrap_err());
        assert!(
            e.contains("hand.toml") && e.contains("bridge.hand_joints") && e.contains("\"joint_12\" is mapped twice"),
            "{e}"
        );
        let e = DEFAULT_TOML.replace("start_max_error_rad = 0.8", "start_max_error_rad = -1.0");
        assert!(format!("{:#}", Config::from_toml_str(&e, "c").unwrap_err()).contains("slave.start_max_error_rad"));
    }

    #[test]
    fn overlay_errors_name_the_file_and_the_key() {
        let e = Config::from_overlay_str(
            "[slave]
plant = \"hydraulic\"\n",
            "mine.toml",
        )
        .unwrap_err();
        assert!(format!("{e:#}").contains("mine.toml") && format!("{e:#}").contains("slave.plant"), "{e:#}");
        let e = Config::from_overlay_str("[slave.controller.impedance]\nstifness = [1.0]\n", "mine.toml").unwrap_err();
        assert!(format!("{e:#}").contains("stifness"), "{e:#}");
        let e = Config::from_overlay_str("[run]\nstages = [\"master\", \"plant\"]\n", "mine.toml").unwrap_err();
        assert!(format!("{e:#}").contains("slave.plant"), "{e:#}");
        assert!(Config::from_overlay_str("[run\n", "mine.toml").is_err());
    }
}
