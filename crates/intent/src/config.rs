//! Estimator configuration.

use serde::{Deserialize, Serialize};

use crate::JitterConfig;

/// The Allegro reference grasp (rad, `joint_0..joint_15`): fingers curled
/// (proximal 0.6, medial 0.6, distal 0.4, no abduction), thumb rotated
/// toward the palm (1.2) and curled (0.6, 0.4, 0.5), so the four
/// fingertips surround an object in front of the palm (x > 0).
pub const ALLEGRO_REFERENCE: [f64; 16] =
    [0.0, 0.6, 0.6, 0.4, 0.0, 0.6, 0.6, 0.4, 0.0, 0.6, 0.6, 0.4, 1.2, 0.6, 0.4, 0.5];

/// How angular velocity becomes orientation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integration {
    /// The paper: `θ += ω dt`, `R = Rodrigues(θ)`.
    #[default]
    Paper,
    /// On SO(3): `R ← exp([ω] dt) R` (ω is in the hand frame, so the
    /// update multiplies from the left), `θ = log R`.
    So3,
}

/// Where the contacts and fingertip motion of the object Jacobian `J_o`
/// come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactModel {
    /// The paper: the glove's joint rates superposed on the *hand's* screws
    /// at one fixed reference grasp (`J_HG`), contacts = the hand's
    /// fingertips there. θ is the rotation the Allegro's fingertips would
    /// give the object, not the operator's: its scale depends on the two
    /// hands' sizes and on the object (docs/intent-accuracy.md).
    #[default]
    Paper,
    /// The operator's own grasp, measured by the glove at every sample:
    /// fingertip positions and velocities from the glove's kinematics at
    /// the current encoders (all five tips), `[v; ω]` by least squares over
    /// the rigid-body contact model, then mirrored into the hand's frame.
    /// Each 2-DoF finger measures its contact's direction from the knuckle;
    /// the contacts held since the grasp give the distance (docs/intent.md,
    /// "Glove grasp"). The contacts are wherever the operator's fingertips
    /// were at the grasp, so the
    /// object's size and shape need not be known; θ is the operator's
    /// rotation (up to the glove's projection, which calibration removes).
    Glove,
}

/// Configuration of [`crate::IntentEstimator`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorConfig {
    /// Paper or SO(3) integration.
    pub integration: Integration,
    /// The paper's reference-grasp `J_o` or the glove-measured grasp.
    pub contacts: ContactModel,
    /// The paper's rotation-only mode: v = 0, d stays 0.
    pub rotation_only: bool,
    /// Rank threshold of pinv(J_o), relative to the largest singular value.
    pub rcond: f64,
    /// Encoders are accepted within their URDF range widened by this (rad).
    pub range_margin: f64,
    /// A gap between accepted samples longer than this (s) re-anchors:
    /// nothing is integrated across it (counted in `gaps`).
    pub max_gap_s: f64,
    /// Hand reference (grasp) configuration, `q` order of the hand model.
    pub hand_reference: Vec<f64>,
    /// [`ContactModel::Glove`]: a joint whose readings are both within this
    /// (rad) of a URDF limit rests on its stop, and its column leaves the
    /// fingertip's measured span: it cannot follow the object past the stop.
    /// A few standard deviations of the encoders' noise (and more than one
    /// encoder step).
    pub stop_band_rad: f64,
    /// The encoders' jitter filter before differencing ([`JitterConfig`];
    /// off by default, as in the paper).
    pub jitter: JitterConfig,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        Self {
            integration: Integration::Paper,
            contacts: ContactModel::Paper,
            rotation_only: true,
            rcond: 1e-6,
            range_margin: 0.05,
            max_gap_s: 0.25,
            hand_reference: ALLEGRO_REFERENCE.to_vec(),
            stop_band_rad: 0.01,
            jitter: JitterConfig::OFF,
        }
    }
}
