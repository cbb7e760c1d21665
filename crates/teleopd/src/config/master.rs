//! `[master]`: the operator site (glove source, intent estimator, predictor).

use std::collections::BTreeMap;

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use telehand_glove::{Axis, MotionModel, Shape};
use telehand_intent::{ContactModel, Integration};

use super::{Resource, check};

/// One rotation task of the synthetic operator.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TaskConfig {
    /// "x", "y" or "z".
    pub axis: Axis,
    /// "cube", "cylinder" or "sphere".
    pub shape: Shape,
    /// Object size (m).
    pub size_m: f64,
    /// Task length (s).
    pub duration_s: f64,
}

/// `master.predictor`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, Hash)]
#[serde(rename_all = "kebab-case")]
pub enum PredictorKind {
    /// The paper's attention-CNN (weights from `master.model`).
    AttentionCnn,
    /// The paper's benchmark LSTM (weights from `master.model`).
    Lstm,
    /// Constant velocity over the last samples.
    ConstantVelocity,
    /// A constant-acceleration Kalman filter.
    Kalman,
    /// The last sample, held (no prediction).
    Hold,
}

impl PredictorKind {
    /// Every kind, in the order the configuration documents them.
    pub const ALL: [PredictorKind; 5] = [
        PredictorKind::AttentionCnn,
        PredictorKind::Lstm,
        PredictorKind::ConstantVelocity,
        PredictorKind::Kalman,
        PredictorKind::Hold,
    ];

    /// The configuration's name (`attention-cnn`, ...), which is also the
    /// predictor's `Predictor::name`.
    pub fn as_str(self) -> &'static str {
        match self {
            PredictorKind::AttentionCnn => "attention-cnn",
            PredictorKind::Lstm => "lstm",
            PredictorKind::ConstantVelocity => "constant-velocity",
            PredictorKind::Kalman => "kalman",
            PredictorKind::Hold => "hold",
        }
    }

    /// Whether the predictor is a trained network read from `master.model`.
    pub fn is_learned(self) -> bool {
        matches!(self, PredictorKind::AttentionCnn | PredictorKind::Lstm)
    }
}

impl std::fmt::Display for PredictorKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for PredictorKind {
    type Err = anyhow::Error;

    fn from_str(s: &str) -> Result<Self> {
        match PredictorKind::ALL.into_iter().find(|k| k.as_str() == s) {
            Some(k) => Ok(k),
            None => {
                let names: Vec<&str> = PredictorKind::ALL.iter().map(|k| k.as_str()).collect();
                bail!("unknown predictor {s:?}, expected one of {}", names.join(", "))
            }
        }
    }
}

/// `master.lookahead`: how the lookahead is chosen; in the TOML `"auto"`
/// or a number of samples (>= 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lookahead {
    /// From the measured delay.
    Auto,
    /// Fixed number of samples.
    Fixed(usize),
}

impl Serialize for Lookahead {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Lookahead::Auto => s.serialize_str("auto"),
            Lookahead::Fixed(n) => s.serialize_u64(*n as u64),
        }
    }
}

impl<'de> Deserialize<'de> for Lookahead {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Lookahead;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("\"auto\" or a number of samples >= 0")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<Lookahead, E> {
                if v == "auto" {
                    Ok(Lookahead::Auto)
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Str(v), &self))
                }
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<Lookahead, E> {
                usize::try_from(v)
                    .map(Lookahead::Fixed)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Signed(v), &self))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<Lookahead, E> {
                usize::try_from(v)
                    .map(Lookahead::Fixed)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Unsigned(v), &self))
            }
        }
        d.deserialize_any(V)
    }
}

/// `master.rate_fit`: the curve fitted to θ over `master.rate_window_ms`
/// whose slope at the newest sample is the intent's ω.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum RateFit {
    /// A line: its slope is the rate at the window's centre, half the
    /// window behind the sample.
    Linear,
    /// A parabola, its slope taken at the newest sample: no lag on a turn
    /// that speeds up or slows down at a steady rate, at the cost of more
    /// of the encoders' noise for the same window.
    #[default]
    Quadratic,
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

/// `[master]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MasterConfig {
    /// Glove rate (Hz).
    pub glove_rate_hz: f64,
    /// The synthetic operator's profile: a named one ("steady", "fast",
    /// ...) or a personalised one ("fast#77", that profile varied by seed
    /// 77 as the dataset's operators are; `OperatorProfile::resolve`).
    pub operator: String,
    /// The synthetic operator's motion family: "move-and-wait" (the
    /// profile's own moves and waits), "sines" or "via-points"
    /// (`telehand_glove::MotionModel`).
    #[serde(default)]
    pub motion: MotionModel,
    /// Tasks in order.
    pub tasks: Vec<TaskConfig>,
    /// "paper" (θ += ω dt) or "so3".
    pub integration: Integration,
    /// Intent estimator: "glove" (the operator's grasp measured by the
    /// glove) or "paper" (the hand's reference grasp).
    pub estimator: ContactModel,
    /// Operator calibration file ("" = none; see [`super::Resource::open`]
    /// for how a path is found).
    pub calibration: String,
    /// Predictor kind.
    pub predictor: PredictorKind,
    /// Model weights of a learned predictor (see [`super::Resource::open`]).
    pub model: String,
    /// "auto" or a number of samples.
    pub lookahead: Lookahead,
    /// The robot's response lag the automatic lookahead assumes until the
    /// slave reports the one it measured (`HandState::response_lag_ns`), ms.
    pub response_lag_ms: f64,
    /// The goal's angular velocity sent with each intent (`Intent::omega`,
    /// which the slave feeds forward without a predicted trajectory) is the
    /// slope at the newest sample of a least-squares fit (`rate_fit`) to θ
    /// over this window (ms): the per-sample ω is the encoders' noise
    /// differentiated.
    #[serde(default = "default_rate_window_ms")]
    pub rate_window_ms: f64,
    /// The curve fitted over `rate_window_ms`: "quadratic" (its slope at the
    /// newest sample) or "linear" (its slope, the rate half the window
    /// back).
    #[serde(default)]
    pub rate_fit: RateFit,
    /// With the parabola, the longest window the rate's fit may grow to
    /// (ms): the intersection of confidence intervals picks, per axis and
    /// sample, the longest window from `rate_window_ms` up whose slope
    /// agrees with every shorter one's. At or below `rate_window_ms`: the
    /// window is fixed.
    #[serde(default = "default_rate_window_max_ms")]
    pub rate_window_max_ms: f64,
    /// The half-width of each window's interval, in standard errors of its
    /// slope.
    #[serde(default = "default_rate_ici_gamma")]
    pub rate_ici_gamma: f64,
    /// Cap on the lookahead (samples).
    pub max_lookahead: usize,
    /// The encoders' jitter filter (`telehand_intent::JitterFilter`): its
    /// cutoff while the hand is still (Hz); 0 turns it off.
    #[serde(default)]
    pub jitter_cutoff_hz: f64,
    /// Cutoff added per rad/s of the encoders' rate (Hz per rad/s).
    #[serde(default)]
    pub jitter_speed_gain: f64,
    /// Cutoff of the rate estimate that sets the filter's cutoff (Hz).
    #[serde(default = "default_jitter_speed_cutoff_hz")]
    pub jitter_speed_cutoff_hz: f64,
    /// How fast the filter's speed floor may rise (rad/s per s); 0: none.
    #[serde(default)]
    pub jitter_speed_floor_rise: f64,
    /// The margin above the floor the speed must pass before the cutoff
    /// rises, as a share of the floor; 0: none.
    #[serde(default)]
    pub jitter_speed_floor_margin: f64,
    /// How long (s) after the glove's first sample (or a gap) θ is held
    /// while the filter settles onto a still hand; the first motion ends
    /// it. 0: none.
    #[serde(default)]
    pub jitter_settle_s: f64,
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

fn default_jitter_speed_cutoff_hz() -> f64 {
    1.0
}

fn default_rate_window_max_ms() -> f64 {
    250.0
}

fn default_rate_ici_gamma() -> f64 {
    1.5
}

fn default_rate_window_ms() -> f64 {
    150.0
}

impl MasterConfig {
    /// The intent estimator's configuration: the estimator, the
    /// integration and the jitter filter of this section, the rest the
    /// estimator's defaults.
    pub fn estimator_config(&self) -> telehand_intent::EstimatorConfig {
        telehand_intent::EstimatorConfig {
            integration: self.integration,
            contacts: self.estimator,
            jitter: telehand_intent::JitterConfig {
                min_cutoff_hz: self.jitter_cutoff_hz,
                speed_gain: self.jitter_speed_gain,
                speed_cutoff_hz: self.jitter_speed_cutoff_hz,
                speed_floor_rise: self.jitter_speed_floor_rise,
                speed_floor_margin: self.jitter_speed_floor_margin,
                settle_s: self.jitter_settle_s,
            },
            ..telehand_intent::EstimatorConfig::default()
        }
    }

    /// The operator calibration `calibration` names (where it was read, see
    /// [`Resource::origin`], and its contents), checked against the glove
    /// model and `estimator`; `None` when the key is empty.
    pub fn load_calibration(&self) -> Result<Option<(String, telehand_intent::Calibration)>> {
        if self.calibration.is_empty() {
            return Ok(None);
        }
        let file = Resource::open(&self.calibration)?;
        let c = telehand_intent::Calibration::from_toml_str(file.text()?, file.origin())?;
        let glove = telehand_kinematics::Model::from_urdf_str(telehand_intent::GLOVE_URDF)?;
        c.check_matches(&glove.name, self.estimator, file.origin())?;
        Ok(Some((file.origin().to_string(), c)))
    }

    /// What the recording says of the estimator and the calibration the
    /// master applies (MCAP metadata `telehand.calibration`).
    pub fn calibration_metadata(&self) -> Result<BTreeMap<String, String>> {
        let mut m = BTreeMap::new();
        let estimator = match self.estimator {
            ContactModel::Glove => "glove",
            ContactModel::Paper => "paper",
        };
        m.insert("estimator".to_string(), estimator.to_string());
        m.insert("file".to_string(), self.calibration.clone());
        if let Some((path, c)) = self.load_calibration()? {
            m.insert("path".into(), path);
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

    /// Checks ranges and names, and reads the calibration file; errors
    /// name the key (`master.…`).
    pub fn validate(&self) -> Result<()> {
        check::positive("master.glove_rate_hz", self.glove_rate_hz)?;
        if let Err(e) = telehand_glove::OperatorProfile::resolve(&self.operator) {
            bail!("master.operator: {e}");
        }
        if self.tasks.is_empty() {
            bail!("master.tasks: must hold at least one task, got []");
        }
        for (i, t) in self.tasks.iter().enumerate() {
            check::positive(&format!("master.tasks[{i}].size_m"), t.size_m)?;
            check::positive(&format!("master.tasks[{i}].duration_s"), t.duration_s)?;
        }
        if self.predictor.is_learned() && self.model.is_empty() {
            bail!("master.model: predictor {} reads its weights from here, got \"\"", self.predictor);
        }
        check::positive_count("master.max_lookahead", self.max_lookahead as u64)?;
        if let Lookahead::Fixed(m) = self.lookahead
            && m > self.max_lookahead
        {
            bail!("master.lookahead: must be at most master.max_lookahead ({}), got {m}", self.max_lookahead);
        }
        check::non_negative("master.response_lag_ms", self.response_lag_ms)?;
        check::positive("master.rate_window_ms", self.rate_window_ms)?;
        check::non_negative("master.rate_window_max_ms", self.rate_window_max_ms)?;
        check::positive("master.rate_ici_gamma", self.rate_ici_gamma)?;
        check::non_negative("master.jitter_cutoff_hz", self.jitter_cutoff_hz)?;
        check::non_negative("master.jitter_speed_gain", self.jitter_speed_gain)?;
        check::positive("master.jitter_speed_cutoff_hz", self.jitter_speed_cutoff_hz)?;
        check::non_negative("master.jitter_speed_floor_rise", self.jitter_speed_floor_rise)?;
        check::non_negative("master.jitter_speed_floor_margin", self.jitter_speed_floor_margin)?;
        check::non_negative("master.jitter_settle_s", self.jitter_settle_s)?;
        if self.glove_source == GloveSourceKind::Udp {
            check::socket_address("master.udp_bind", &self.udp_bind)?;
        }
        check::positive("master.glove_max_age_ms", self.glove_max_age_ms)?;
        check::positive("master.feedback_rate_hz", self.feedback_rate_hz)?;
        check::positive("master.feedback_hold_ms", self.feedback_hold_ms)?;
        if !self.feedback_udp.is_empty() {
            check::socket_address("master.feedback_udp", &self.feedback_udp)?;
        }
        if !self.calibration.is_empty() {
            self.load_calibration().context("master.calibration")?;
        }
        Ok(())
    }
}
