//! The glove-to-hand binding, as data.

use std::path::Path;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use telehand_kinematics::Model;

use crate::{IntentError, Result};

/// The shipped Dexmo-to-Allegro binding (`bindings/dexmo_to_allegro.toml`).
pub const DEXMO_TO_ALLEGRO_TOML: &str = include_str!("../bindings/dexmo_to_allegro.toml");

/// Which glove encoder drives which hand joints of which chain (the
/// paper's superposition of serial-chain kinematics), loaded from TOML
/// (`deny_unknown_fields`). See `bindings/dexmo_to_allegro.toml` and
/// `docs/intent.md`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Binding {
    /// Name of the binding.
    pub name: String,
    /// Name of the glove model (informative).
    pub glove_model: String,
    /// Name of the hand model (informative).
    pub hand_model: String,
    /// Reflection between the glove's and the hand's palm frames: `"y"`
    /// (left glove, right hand: y -> -y) or `"none"`.
    pub mirror: String,
    /// Glove encoders that drive nothing, on purpose.
    #[serde(default)]
    pub dropped: Vec<String>,
    /// One entry per hand chain.
    pub chains: Vec<ChainBinding>,
}

/// The binding of one hand chain.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainBinding {
    /// The hand's fingertip frame of the chain (the contact).
    pub hand_tip: String,
    /// The glove's fingertip frame of the matching chain.
    pub glove_tip: String,
    /// The glove encoders bound to this chain.
    pub binds: Vec<JointBinding>,
}

/// One glove encoder driving hand joints:
/// `q̇_hand[j] = sign · gain[j] · q̇_glove`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointBinding {
    /// Glove joint (encoder) name.
    pub glove: String,
    /// Hand joint names, all on the chain's support.
    pub hand: Vec<String>,
    /// One gain per hand joint.
    pub gain: Vec<f64>,
    /// +1 or -1 (the net sign after mirroring).
    pub sign: f64,
}

/// A binding checked against the two models: indices instead of names.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolvedBinding {
    /// Per chain: the hand tip frame id and the glove tip frame id.
    pub tips: Vec<(usize, usize)>,
    /// `(chain, glove q index, hand v index, sign·gain)` for every bound
    /// pair.
    pub terms: Vec<(usize, usize, usize, f64)>,
}

impl Binding {
    /// The shipped Dexmo-to-Allegro binding.
    pub fn dexmo_to_allegro() -> Self {
        Self::from_toml_str(DEXMO_TO_ALLEGRO_TOML, "<embedded dexmo_to_allegro.toml>")
            .expect("the embedded binding parses")
    }

    /// Parses a binding; `origin` names it in messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| IntentError::Toml { origin: origin.to_string(), message: e.to_string() })
    }

    /// Loads a binding file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text =
            std::fs::read_to_string(path).map_err(|error| IntentError::Io { path: path.to_path_buf(), error })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The reflection matrix's diagonal.
    fn mirror_diag(&self) -> Result<Vector3<f64>> {
        match self.mirror.as_str() {
            "y" => Ok(Vector3::new(1.0, -1.0, 1.0)),
            "x" => Ok(Vector3::new(-1.0, 1.0, 1.0)),
            "z" => Ok(Vector3::new(1.0, 1.0, -1.0)),
            "none" => Ok(Vector3::new(1.0, 1.0, 1.0)),
            m => Err(self.err(format!("mirror '{m}': expected \"x\", \"y\", \"z\" or \"none\""))),
        }
    }

    /// A point or velocity vector of the glove frame in the hand frame.
    pub fn mirror_vector(&self, v: &Vector3<f64>) -> Vector3<f64> {
        v.component_mul(&self.mirror_diag().unwrap_or(Vector3::repeat(1.0)))
    }

    /// A rotation vector (or angular velocity) of the glove frame in the
    /// hand frame: a pseudo-vector, so `-M ω` under a reflection `M`.
    pub fn mirror_rotation(&self, w: &Vector3<f64>) -> Vector3<f64> {
        let d = self.mirror_diag().unwrap_or(Vector3::repeat(1.0));
        let det = d.x * d.y * d.z;
        w.component_mul(&d) * det
    }

    fn err(&self, why: String) -> IntentError {
        IntentError::Binding { binding: self.name.clone(), why }
    }

    fn missing(&self, element: &'static str, name: &str, model: &'static str) -> IntentError {
        IntentError::MissingName { binding: self.name.clone(), element, name: name.to_string(), model }
    }

    /// Checks the binding against the glove and hand models: every name
    /// exists, hand joints lie on their chain, gains are finite and match
    /// the joints, signs are ±1, every glove encoder is bound or dropped.
    pub fn resolve(&self, glove: &Model, hand: &Model) -> Result<ResolvedBinding> {
        self.mirror_diag()?;
        let mut tips = Vec::new();
        let mut terms = Vec::new();
        let mut used = vec![false; glove.nv];
        for d in &self.dropped {
            let j = glove.joint_id(d).map_err(|_| self.missing("joint", d, "glove"))?;
            used[glove.joints[j].idx_v] = true;
        }
        for (c, chain) in self.chains.iter().enumerate() {
            let ht = hand.frame_id(&chain.hand_tip).map_err(|_| self.missing("frame", &chain.hand_tip, "hand"))?;
            let gt = glove.frame_id(&chain.glove_tip).map_err(|_| self.missing("frame", &chain.glove_tip, "glove"))?;
            tips.push((ht, gt));
            let support = hand.frame_support(ht);
            for b in &chain.binds {
                let gj = glove.joint_id(&b.glove).map_err(|_| self.missing("joint", &b.glove, "glove"))?;
                if !(b.sign == 1.0 || b.sign == -1.0) {
                    return Err(self.err(format!("'{}': sign {} is not +1 or -1", b.glove, b.sign)));
                }
                if b.hand.len() != b.gain.len() || b.hand.is_empty() {
                    return Err(self.err(format!(
                        "'{}': {} hand joints but {} gains",
                        b.glove,
                        b.hand.len(),
                        b.gain.len()
                    )));
                }
                let gi = glove.joints[gj].idx_v;
                used[gi] = true;
                for (h, g) in b.hand.iter().zip(&b.gain) {
                    let hj = hand.joint_id(h).map_err(|_| self.missing("joint", h, "hand"))?;
                    if !support.contains(&hj) {
                        return Err(self.err(format!("hand joint '{h}' is not on the chain of '{}'", chain.hand_tip)));
                    }
                    if !g.is_finite() {
                        return Err(self.err(format!("'{}' -> '{h}': gain is not finite", b.glove)));
                    }
                    terms.push((c, gi, hand.joints[hj].idx_v, b.sign * g));
                }
            }
        }
        if let Some(i) = used.iter().position(|u| !u) {
            let name = &glove.joints[i + 1].name;
            return Err(self.err(format!("glove encoder '{name}' is neither bound nor listed in `dropped`")));
        }
        if tips.is_empty() {
            return Err(self.err("no chains".to_string()));
        }
        Ok(ResolvedBinding { tips, terms })
    }
}
