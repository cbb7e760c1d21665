//! The daemon's configuration: one TOML file over an embedded default,
//! parsed once into typed sections (enums, numbers, checked paths) and
//! validated once; each stage is built from its own section.
//!
//! Every error names the file and the key: `mine.toml: slave.plant_hz: must
//! be > 0, got -1`, `mine.toml: slave.plant: unknown variant `hydraulic`,
//! expected `rust` or `external``. Unknown keys and unknown names are
//! errors, never defaults.
//!
//! Files a key names (`master.model`, `master.calibration`, `slave.urdf`)
//! are read from disk when they exist, else from the copies built into the
//! binary ([`Resource`]), so an installed `teleopd` needs no source tree.

use anyhow::{Context, Result, anyhow, bail};
use serde::{Deserialize, Serialize};

mod master;
mod resource;
mod run;
mod slave;

pub use master::{GloveSourceKind, Lookahead, MasterConfig, PredictorKind, RateFit, TaskConfig};
pub use resource::{EMBEDDED, FOXGLOVE_LAYOUT_NAME, HAND_URDF_NAME, Resource};
pub use run::{PlantProcessConfig, RunConfig, Stage};
pub use slave::{ClockKind, FeedForwardRate, GraspKind, PlantKind, SlaveConfig};

/// The embedded default (config/teleopd.toml).
pub const DEFAULT_TOML: &str = include_str!("../../../config/teleopd.toml");

/// The built-in hand URDF's movable joints in q order (read once), which
/// `bridge.hand_joints` maps.
pub fn hand_urdf_joint_names() -> Result<&'static [String]> {
    static NAMES: std::sync::OnceLock<std::result::Result<Vec<String>, String>> = std::sync::OnceLock::new();
    let names = NAMES.get_or_init(|| {
        let urdf = Resource::embedded(HAND_URDF_NAME).expect("the hand URDF is built in");
        let text = urdf.text().map_err(|e| format!("{e:#}"))?;
        telehand_kinematics::Model::from_urdf_str(text)
            .map(|m| m.joint_names().map(String::from).collect())
            .map_err(|e| format!("{}: {e}", urdf.origin()))
    });
    names.as_deref().map_err(|e| anyhow!("{e}"))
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

/// `[link]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LinkConfig {
    /// Profile operator → robot: a built-in name or a profile file.
    pub to_robot: String,
    /// Profile robot → operator.
    pub to_operator: String,
}

impl LinkConfig {
    /// Both profiles loaded as the link stage loads them (a file is read
    /// and checked, with the delay trace it names).
    pub fn validate(&self) -> Result<()> {
        for (key, name) in [("link.to_robot", &self.to_robot), ("link.to_operator", &self.to_operator)] {
            telehand_link_emulator::Profile::by_name_or_path(name).map_err(|e| anyhow!("{key}: {e}"))?;
        }
        Ok(())
    }
}

/// Range checks whose errors read `KEY: must be …, got VALUE`.
pub(crate) mod check {
    use anyhow::{Result, bail};

    /// A finite number > 0 (rates, periods, sizes).
    pub fn positive(key: &str, v: f64) -> Result<()> {
        if !(v.is_finite() && v > 0.0) {
            bail!("{key}: must be > 0, got {v}");
        }
        Ok(())
    }

    /// A finite number >= 0 (lags, margins, gains).
    pub fn non_negative(key: &str, v: f64) -> Result<()> {
        if !(v.is_finite() && v >= 0.0) {
            bail!("{key}: must be >= 0, got {v}");
        }
        Ok(())
    }

    /// A probability or share in [0, 1].
    pub fn probability(key: &str, v: f64) -> Result<()> {
        if !(0.0..=1.0).contains(&v) {
            bail!("{key}: must be in [0, 1], got {v}");
        }
        Ok(())
    }

    /// A fraction of a limit in (0, 1].
    pub fn fraction(key: &str, v: f64) -> Result<()> {
        if !(v > 0.0 && v <= 1.0) {
            bail!("{key}: must be in (0, 1], got {v}");
        }
        Ok(())
    }

    /// A count or duration in whole units > 0.
    pub fn positive_count(key: &str, n: u64) -> Result<()> {
        if n == 0 {
            bail!("{key}: must be > 0, got 0");
        }
        Ok(())
    }

    /// "HOST:PORT" that resolves.
    pub fn socket_address(key: &str, a: &str) -> Result<()> {
        use std::net::ToSocketAddrs as _;
        if !a.to_socket_addrs().map(|mut it| it.next().is_some()).unwrap_or(false) {
            bail!("{key}: must be \"HOST:PORT\", got {a:?}");
        }
        Ok(())
    }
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

/// A TOML document as a table; a syntax error names `origin` and the line.
fn parse_table(text: &str, origin: &str) -> Result<toml::Table> {
    toml::from_str(text).map_err(|e| anyhow!("{origin}: {e}"))
}

/// The typed configuration of a (merged) table. toml names the key of a
/// type error, an unknown variant or an unknown field (`in `slave.plant``);
/// the message is rewritten to `origin: slave.plant: …`.
fn typed(table: toml::Table, origin: &str) -> Result<Config> {
    toml::Value::Table(table).try_into().map_err(|e: toml::de::Error| {
        let text = e.to_string();
        let key = text.lines().rev().find_map(|l| l.strip_prefix("in `").and_then(|l| l.strip_suffix('`')));
        match key {
            Some(key) => anyhow!("{origin}: {key}: {}", e.message().trim_end()),
            None => anyhow!("{origin}: {}", text.trim_end()),
        }
    })
}

impl Default for Config {
    fn default() -> Self {
        Config::from_toml_str(DEFAULT_TOML, "<embedded default>").expect("the embedded default configuration is valid")
    }
}

impl Config {
    /// Parses and validates a whole configuration (every section; nothing
    /// merged); `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let config = typed(parse_table(text, origin)?, origin)?;
        config.validate().with_context(|| origin.to_string())?;
        Ok(config)
    }

    /// Reads a configuration file.
    ///
    /// The file overrides the embedded default: it need only hold the keys
    /// it changes (tables merge key by key; a value, array included,
    /// replaces the default's). Unknown keys are still errors.
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?;
        Self::from_overlay_str(&text, &path.display().to_string())
    }

    /// A configuration from TOML that overrides the embedded default (see
    /// [`Config::from_file`]); `origin` names it in errors.
    pub fn from_overlay_str(text: &str, origin: &str) -> Result<Self> {
        let overlay = parse_table(text, origin)?;
        let mut merged = parse_table(DEFAULT_TOML, "<embedded default>")?;
        merge(&mut merged, overlay);
        let config = typed(merged, origin)?;
        config.validate().with_context(|| origin.to_string())?;
        Ok(config)
    }

    /// Checks every section's ranges and names, and what crosses sections;
    /// each error names its key (the loaders add the file).
    pub fn validate(&self) -> Result<()> {
        self.run.validate()?;
        self.master.validate()?;
        self.link.validate()?;
        self.slave.validate()?;
        if self.run.stages.contains(&Stage::Plant) && self.slave.plant != PlantKind::External {
            bail!(
                "run.stages: has \"plant\" but slave.plant is {:?}: set slave.plant = \"external\"",
                self.slave.plant.as_str()
            );
        }
        self.plant.validate()?;
        self.bridge.validate()?;
        self.dds.validate()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The error of `overlay` over the default, as printed.
    fn overlay_error(overlay: &str) -> String {
        format!("{:#}", Config::from_overlay_str(overlay, "config/x.toml").unwrap_err())
    }

    #[test]
    fn default_is_valid_and_round_trips() {
        let c = Config::default();
        let text = toml::to_string(&c).unwrap();
        assert_eq!(Config::from_toml_str(&text, "x").unwrap(), c);
        assert_eq!(c.master.lookahead, Lookahead::Auto);
        assert_eq!(
            (c.master.predictor, c.slave.plant, c.slave.clock),
            (PredictorKind::AttentionCnn, PlantKind::Rust, ClockKind::Shared)
        );
        assert_eq!(c.master.tasks[1].axis, telehand_glove::Axis::X);
        assert_eq!(c.master.tasks[1].shape, telehand_glove::Shape::Cylinder);
        // A fixed lookahead writes back as a number.
        let mut f = c.clone();
        f.master.lookahead = Lookahead::Fixed(7);
        let text = toml::to_string(&f).unwrap();
        assert!(text.contains("lookahead = 7"), "{text}");
        assert_eq!(Config::from_toml_str(&text, "x").unwrap(), f);
    }

    /// Out-of-range numbers: each error names the file, the key, the bound
    /// and the value.
    #[test]
    fn out_of_range_values_name_the_file_and_the_key() {
        for (overlay, expected) in [
            ("[slave]\nplant_hz = -1.0", "config/x.toml: slave.plant_hz: must be > 0, got -1"),
            ("[slave]\nplant_hz = 0.0", "config/x.toml: slave.plant_hz: must be > 0, got 0"),
            ("[slave]\nimpedance_hz = nan", "config/x.toml: slave.impedance_hz: must be > 0, got NaN"),
            (
                "[slave]\nimpedance_hz = 2000.0",
                "config/x.toml: slave.impedance_hz: must be at most slave.plant_hz (1000), got 2000",
            ),
            (
                "[slave]\nresolved_rate_hz = 500.0",
                "config/x.toml: slave.resolved_rate_hz: must be at most slave.impedance_hz (333), got 500",
            ),
            ("[slave]\nstate_rate_hz = inf", "config/x.toml: slave.state_rate_hz: must be > 0, got inf"),
            ("[slave]\nsize_m = 0.0", "config/x.toml: slave.size_m: must be > 0, got 0"),
            ("[slave]\ngoal_timeout_ms = -5.0", "config/x.toml: slave.goal_timeout_ms: must be > 0, got -5"),
            ("[slave]\nplant_timeout_ms = 0.0", "config/x.toml: slave.plant_timeout_ms: must be > 0, got 0"),
            (
                "[slave]\ngrasp_inset_m = -0.001",
                "config/x.toml: slave.grasp_inset_m: must be in [0, 0.01) m, got -0.001",
            ),
            ("[slave]\nfeedback_deadband_n = -0.1", "config/x.toml: slave.feedback_deadband_n: must be >= 0, got -0.1"),
            (
                "[slave]\nfeedback_full_scale_n = 0.05",
                "config/x.toml: slave.feedback_full_scale_n: must be above slave.feedback_deadband_n (0.1), got 0.05",
            ),
            ("[slave]\nstart_ramp_s = 0.0", "config/x.toml: slave.start_ramp_s: must be > 0, got 0"),
            (
                "[slave.controller.resolved_rate]\neta = -4.0",
                "config/x.toml: slave.controller.resolved_rate.eta: must be > 0, got -4",
            ),
            (
                "[slave.controller.resolved_rate]\nslip_compensation_s = -1.0",
                "config/x.toml: slave.controller.resolved_rate.slip_compensation_s: must be >= 0, got -1",
            ),
            (
                "[slave.controller.resolved_rate]\nslip_speed_headroom = 0.5",
                "config/x.toml: slave.controller.resolved_rate.slip_speed_headroom: must be >= 1 (times max_angular_speed), got 0.5",
            ),
            (
                "[slave.controller.resolved_rate]\nsphere_slip_speed_headroom = nan",
                "config/x.toml: slave.controller.resolved_rate.sphere_slip_speed_headroom: must be >= 1 (times max_angular_speed), got NaN",
            ),
            (
                "[slave.controller.resolved_rate]\nsphere_max_angular_speed = -2.0",
                "config/x.toml: slave.controller.resolved_rate.sphere_max_angular_speed: must be >= 0, got -2",
            ),
            (
                "[slave.controller.resolved_rate]\nvelocity_fraction = 1.5",
                "config/x.toml: slave.controller.resolved_rate.velocity_fraction: must be in (0, 1], got 1.5",
            ),
            (
                "[slave.controller.impedance]\nstiffness = [1.0, -1.0, 1.0, 1.0]",
                "config/x.toml: slave.controller.impedance.stiffness[1]: must be >= 0, got -1",
            ),
            (
                "[slave.controller.watchdog]\nsafe_grip = 1.2",
                "config/x.toml: slave.controller.watchdog.safe_grip: must be in [0, 1], got 1.2",
            ),
            (
                "[slave.controller.grasp_force]\nmax_iterations = 0",
                "config/x.toml: slave.controller.grasp_force.max_iterations: must be > 0, got 0",
            ),
            ("[master]\nglove_rate_hz = -1.0", "config/x.toml: master.glove_rate_hz: must be > 0, got -1"),
            ("[master]\nresponse_lag_ms = -1.0", "config/x.toml: master.response_lag_ms: must be >= 0, got -1"),
            ("[slave]\nresponse_lag_ms = -1.0", "config/x.toml: slave.response_lag_ms: must be >= 0, got -1"),
            ("[slave]\nlag_trim_gain = 1.5", "config/x.toml: slave.lag_trim_gain: must be in [0, 1], got 1.5"),
            ("[slave]\nlag_trim_max_ms = -5.0", "config/x.toml: slave.lag_trim_max_ms: must be >= 0, got -5"),
            (
                "[slave]\nlag_trim_window_ms = 250.0",
                "config/x.toml: slave.lag_trim_window_ms: must be at least 500 ms, got 250",
            ),
            ("[master]\nrate_window_ms = 0.0", "config/x.toml: master.rate_window_ms: must be > 0, got 0"),
            ("[master]\nrate_ici_gamma = 0.0", "config/x.toml: master.rate_ici_gamma: must be > 0, got 0"),
            ("[master]\nrate_window_max_ms = -1.0", "config/x.toml: master.rate_window_max_ms: must be >= 0, got -1"),
            (
                "[master]\nrate_fit = \"cubic\"",
                "config/x.toml: master.rate_fit: unknown variant `cubic`, expected `linear` or `quadratic`",
            ),
            ("[master]\njitter_cutoff_hz = -1.0", "config/x.toml: master.jitter_cutoff_hz: must be >= 0, got -1"),
            (
                "[master]\njitter_speed_cutoff_hz = 0.0",
                "config/x.toml: master.jitter_speed_cutoff_hz: must be > 0, got 0",
            ),
            (
                "[master]\njitter_speed_floor_margin = -0.5",
                "config/x.toml: master.jitter_speed_floor_margin: must be >= 0, got -0.5",
            ),
            ("[master]\njitter_settle_s = -1", "config/x.toml: master.jitter_settle_s: must be >= 0, got -1"),
            ("[master]\nmax_lookahead = 0", "config/x.toml: master.max_lookahead: must be > 0, got 0"),
            (
                "[master]\nlookahead = 45",
                "config/x.toml: master.lookahead: must be at most master.max_lookahead (40), got 45",
            ),
            ("[master]\nfeedback_hold_ms = 0.0", "config/x.toml: master.feedback_hold_ms: must be > 0, got 0"),
            ("[master]\ntasks = []", "config/x.toml: master.tasks: must hold at least one task, got []"),
            (
                "[master]\ntasks = [{ axis = \"z\", shape = \"cube\", size_m = 0.05, duration_s = 8.0 }, { axis = \"x\", shape = \"cube\", size_m = -0.05, duration_s = 8.0 }]",
                "config/x.toml: master.tasks[1].size_m: must be > 0, got -0.05",
            ),
            ("[run]\nduration_s = -2.0", "config/x.toml: run.duration_s: must be >= 0, got -2"),
            ("[run]\nheartbeat_timeout_ms = 0", "config/x.toml: run.heartbeat_timeout_ms: must be > 0, got 0"),
            ("[run]\nstages = []", "config/x.toml: run.stages: must name at least one stage, got []"),
            ("[bridge]\ncommand_rate_hz = -3.0", "config/x.toml: bridge.command_rate_hz: must be > 0, got -3"),
        ] {
            let e = overlay_error(overlay);
            assert!(e.starts_with(expected), "{overlay}:\n{e}\nexpected {expected}");
        }
    }

    /// Unknown keys, unknown names and wrong types are errors naming the
    /// file and the key, never a default.
    #[test]
    fn unknown_keys_enums_and_types_name_the_file_and_the_key() {
        for (overlay, expected) in [
            (
                "[slave]\nshape = \"torus\"",
                "config/x.toml: slave.shape: unknown variant `torus`, expected one of `cube`, `cylinder`, `sphere`",
            ),
            (
                "[slave]\nplant = \"hydraulic\"",
                "config/x.toml: slave.plant: unknown variant `hydraulic`, expected `rust` or `external`",
            ),
            ("[slave]\nclock = \"ptp\"", "config/x.toml: slave.clock: unknown variant `ptp`"),
            (
                "[slave]\nfeed_forward_rate = \"now\"",
                "config/x.toml: slave.feed_forward_rate: unknown variant `now`, expected `goal` or `present`",
            ),
            ("[master]\npredictor = \"oracle\"", "config/x.toml: master.predictor: unknown variant `oracle`"),
            ("[master]\nintegration = \"euler\"", "config/x.toml: master.integration: unknown variant `euler`"),
            ("[master]\nestimator = \"camera\"", "config/x.toml: master.estimator: unknown variant `camera`"),
            (
                "[master]\nmotion = \"waves\"",
                "config/x.toml: master.motion: unknown variant `waves`, expected one of `move-and-wait`, `sines`, `via-points`",
            ),
            ("[master]\nglove_source = \"usb\"", "config/x.toml: master.glove_source: unknown variant `usb`"),
            (
                "[master]\nlookahead = \"later\"",
                "config/x.toml: master.lookahead: invalid value: string \"later\", expected \"auto\" or a number of samples >= 0",
            ),
            (
                "[master]\nlookahead = -1",
                "config/x.toml: master.lookahead: invalid value: integer `-1`, expected \"auto\" or a number of samples >= 0",
            ),
            (
                "[master]\noperator = \"nobody\"",
                "config/x.toml: master.operator: operator \"nobody\": unknown profile \"nobody\", expected one of steady,",
            ),
            (
                "[master]\noperator = \"fast#x\"",
                "config/x.toml: master.operator: operator \"fast#x\": the part after '#' must be a seed",
            ),
            (
                "[master]\ntasks = [{ axis = \"w\", shape = \"cube\", size_m = 0.05, duration_s = 8.0 }]",
                "config/x.toml: master.tasks.axis: unknown variant `w`",
            ),
            (
                "[master]\nglove_rate_hz = \"fast\"",
                "config/x.toml: master.glove_rate_hz: invalid type: string \"fast\", expected f64",
            ),
            ("[run]\nstages = [\"master\", \"camera\"]", "config/x.toml: run.stages: unknown variant `camera`"),
            ("[run]\nwait = \"busy\"", "config/x.toml: run.wait: unknown variant `busy`"),
            (
                "[run]\nheartbeat_timeout_ms = -1",
                "config/x.toml: run.heartbeat_timeout_ms: invalid value: integer `-1`, expected u64",
            ),
            ("[link]\nfoo = 1", "config/x.toml: link: unknown field `foo`, expected `to_robot` or `to_operator`"),
            (
                "[slave.controller.impedance]\nstifness = [1.0]",
                "config/x.toml: slave.controller.impedance: unknown field `stifness`",
            ),
            ("[teleop]\nx = 1", "config/x.toml: unknown field `teleop`"),
            ("[link]\nto_robot = \"6g\"", "config/x.toml: link.to_robot: "),
            ("[slave]\ngrasp = \"pinch\"", "config/x.toml: slave.grasp: unknown variant `pinch`"),
            ("[dds]\nnetworks = [\"eth0\"]", "config/x.toml: dds.networks[0]: "),
        ] {
            let e = overlay_error(overlay);
            assert!(e.starts_with(expected), "{overlay}:\n{e}\nexpected {expected}");
        }
        // A TOML syntax error names the file and the line.
        let e = overlay_error("[run\n");
        assert!(e.starts_with("config/x.toml: TOML parse error at line 1"), "{e}");
        // The same checks hold for a whole file (no default merged in).
        let bad = DEFAULT_TOML.replace("[link]", "[link]\nfoo = 1");
        let e = format!("{:#}", Config::from_toml_str(&bad, "cfg.toml").unwrap_err());
        assert!(e.starts_with("cfg.toml: link: unknown field `foo`"), "{e}");
        let spin = DEFAULT_TOML.replace("wait = \"event\"", "wait = \"spin\"");
        assert_eq!(Config::from_toml_str(&spin, "c").unwrap().run.wait, crate::transport::WaitMode::Spin);
        assert_eq!(Config::default().run.wait, crate::transport::WaitMode::Event);
    }

    #[test]
    fn every_predictor_name_parses_back() {
        for k in PredictorKind::ALL {
            assert_eq!(k.as_str().parse::<PredictorKind>().unwrap(), k);
            let c = Config::from_overlay_str(&format!("[master]\npredictor = {:?}\n", k.as_str()), "p.toml").unwrap();
            assert_eq!(c.master.predictor, k);
        }
        assert!(format!("{:#}", "oracle".parse::<PredictorKind>().unwrap_err()).contains("attention-cnn"));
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
        assert_eq!(c.slave.plant, PlantKind::External);
        assert!(c.run.stages.contains(&Stage::Plant));
        assert_eq!(c.slave.grasp_inset_m, 0.003);
        assert_eq!(c.slave.controller.grasp_force.min_normal_force, 1.5);
        // untouched keys keep the default, inside a changed table too
        let (rr, drr) = (&c.slave.controller.resolved_rate, &d.slave.controller.resolved_rate);
        assert_eq!(
            (
                rr.eta,
                rr.max_angular_speed,
                rr.slip_compensation_s,
                rr.slip_speed_headroom,
                rr.sphere_slip_speed_headroom,
                rr.sphere_max_angular_speed
            ),
            (5.0, 3.0, 1.0, 1.5, 1.0, 2.0)
        );
        assert_eq!(
            (rr.feed_forward, rr.lambda_max, rr.position_margin),
            (drr.feed_forward, drr.lambda_max, drr.position_margin)
        );
        assert_eq!(c.slave.controller.watchdog, d.slave.controller.watchdog);
        assert_eq!((c.slave.shape, c.run.seed, &c.master), (d.slave.shape, d.run.seed, &d.master));
        // and the effective configuration the supervisor writes reads back whole
        let written = toml::to_string(&c).unwrap();
        assert_eq!(Config::from_toml_str(&written, "config.toml").unwrap(), c);
    }

    #[test]
    fn glove_source_and_joint_table_are_checked_at_start_up() {
        let c = Config::from_overlay_str("[master]\nglove_source = \"udp\"\nudp_bind = \"127.0.0.1:4000\"\n", "g.toml");
        assert_eq!(c.unwrap().master.glove_source, GloveSourceKind::Udp);
        let e = Config::from_overlay_str("[master]\nglove_source = \"udp\"\nudp_bind = \"nowhere\"\n", "g.toml");
        assert!(
            format!("{:#}", e.unwrap_err())
                .starts_with("g.toml: master.udp_bind: must be \"HOST:PORT\", got \"nowhere\"")
        );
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
    }

    /// Bad files on disk: the error names the file's path and the key.
    #[test]
    fn a_bad_file_names_its_path_and_the_key() {
        let dir = tempfile::tempdir().unwrap();
        for (text, key) in [
            ("[slave]\nplant_hz = -1.0\n", "slave.plant_hz: must be > 0, got -1"),
            ("[master]\nresponse_lag_ms = -1.0\n", "master.response_lag_ms: must be >= 0, got -1"),
            ("[slave]\nshape = \"torus\"\n", "slave.shape: unknown variant `torus`"),
            ("[run]\nstages = []\n", "run.stages: must name at least one stage"),
            // (the URDF and the weights are loaded by `preflight::check`, whose errors name them too)
            (
                "[master]\ncalibration = \"calibration/none.toml\"\n",
                "master.calibration: calibration/none.toml: no such file",
            ),
            ("[link]\nto_robot = 5\n", "link.to_robot: invalid type: integer `5`, expected a string"),
        ] {
            let path = dir.path().join("bad.toml");
            std::fs::write(&path, text).unwrap();
            let e = format!("{:#}", Config::from_file(&path).unwrap_err());
            let expected = format!("{}: {key}", path.display());
            assert!(e.starts_with(&expected), "{text}:\n{e}\nexpected {expected}");
        }
        let missing = dir.path().join("missing.toml");
        let e = format!("{:#}", Config::from_file(&missing).unwrap_err());
        assert!(e.starts_with(&format!("{}: cannot read", missing.display())), "{e}");
    }

    #[test]
    fn cross_section_errors_name_both_keys() {
        let e = overlay_error("[run]\nstages = [\"master\", \"plant\"]\n");
        assert!(e.starts_with("config/x.toml: run.stages: has \"plant\" but slave.plant is \"rust\""), "{e}");
        let e = overlay_error("[master]\ncalibration = \"calibration/none.toml\"\n");
        assert!(e.starts_with("config/x.toml: master.calibration: calibration/none.toml: no such file"), "{e}");
        let e = overlay_error("[master]\npredictor = \"lstm\"\nmodel = \"\"\n");
        assert!(e.starts_with("config/x.toml: master.model: predictor lstm reads its weights from here"), "{e}");
    }
}
