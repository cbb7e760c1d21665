//! Per-operator calibration: the map from the estimated object rotation to
//! the rotation the operator meant, fitted from a short guided routine and
//! kept in a versioned TOML file that travels with the user.
//!
//! The routine ([`Routine`]) prompts the operator, axis by axis, to turn a
//! reference object to known angles and hold it there. The estimator runs
//! uncalibrated meanwhile; the mean estimate over the settled part of each
//! hold is paired with the prompted angle, and [`fit_matrix`] finds the 3 x 3
//! matrix `M` with `θ_intended ≈ M θ_estimated` by least squares. The
//! estimator applies it to every angular velocity
//! ([`crate::IntentEstimator::set_calibration`]), so gain and cross-axis
//! leakage are corrected before prediction.

use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::{ContactModel, IntentError, Result};

/// The `format` key every calibration file holds.
pub const CALIBRATION_FORMAT: &str = "telehand-calibration";
/// The file version this code reads and writes.
pub const CALIBRATION_VERSION: u32 = 1;

/// One operator's calibration for one glove and estimator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// Always [`CALIBRATION_FORMAT`].
    pub format: String,
    /// File version, [`CALIBRATION_VERSION`].
    pub version: u32,
    /// Who performed the routine.
    pub operator: String,
    /// The glove model it was measured with (the URDF's robot name).
    pub glove: String,
    /// The estimator whose output it maps (`"glove"` or `"paper"`).
    pub estimator: ContactModel,
    /// How it was obtained (routine, reference object, source).
    pub routine: String,
    /// The fit.
    pub fit: CalibrationFit,
}

/// The fitted map and how well it fits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationFit {
    /// Rows of `M`: `θ_intended = M θ_estimated` (hand frame, x y z).
    pub matrix: [[f64; 3]; 3],
    /// Holds the fit used.
    pub holds: usize,
    /// RMS over the holds of `|M θ_est − θ_prompted|` (rad).
    pub residual_rms_rad: f64,
}

impl Calibration {
    /// The identity map (no correction).
    pub fn identity(operator: &str, glove: &str, estimator: ContactModel) -> Self {
        Self {
            format: CALIBRATION_FORMAT.into(),
            version: CALIBRATION_VERSION,
            operator: operator.into(),
            glove: glove.into(),
            estimator,
            routine: "none".into(),
            fit: CalibrationFit { matrix: Matrix3::identity().into(), holds: 0, residual_rms_rad: 0.0 },
        }
    }

    /// `M` as a matrix.
    pub fn matrix(&self) -> Matrix3<f64> {
        let m = &self.fit.matrix;
        Matrix3::new(m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2])
    }

    /// Parses a calibration; `origin` (the file) names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let err = |why: String| IntentError::Calibration { file: origin.to_string(), why };
        let table: toml::Table = toml::from_str(text).map_err(|e| err(e.message().to_string()))?;
        // The version first, so a newer file says so instead of failing on
        // a key this version does not know.
        match table.get("format") {
            Some(toml::Value::String(f)) if f == CALIBRATION_FORMAT => {}
            Some(other) => return Err(err(format!("key `format`: expected \"{CALIBRATION_FORMAT}\", found {other}"))),
            None => return Err(err(format!("key `format` is missing (expected \"{CALIBRATION_FORMAT}\")"))),
        }
        match table.get("version") {
            Some(toml::Value::Integer(v)) if *v == i64::from(CALIBRATION_VERSION) => {}
            Some(other) => {
                return Err(err(format!(
                    "key `version`: this telehand reads version {CALIBRATION_VERSION}, found {other}"
                )));
            }
            None => return Err(err("key `version` is missing".into())),
        }
        let c: Calibration = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| err(e.to_string().trim().replace('\n', " ")))?;
        for (r, row) in c.fit.matrix.iter().enumerate() {
            for (k, x) in row.iter().enumerate() {
                if !x.is_finite() {
                    return Err(err(format!("key `fit.matrix`: entry [{r}][{k}] is not finite")));
                }
            }
        }
        let det = c.matrix().determinant();
        if det.is_nan() || det.abs() <= 1e-3 {
            return Err(err(format!(
                "key `fit.matrix`: singular (determinant {det:.3e}); the routine did not cover every axis"
            )));
        }
        if !(c.fit.residual_rms_rad.is_finite() && c.fit.residual_rms_rad >= 0.0) {
            return Err(err("key `fit.residual_rms_rad`: must be a finite number >= 0".into()));
        }
        Ok(c)
    }

    /// Reads a calibration file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text =
            std::fs::read_to_string(path).map_err(|error| IntentError::Io { path: path.to_path_buf(), error })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The file's text (commented TOML).
    pub fn to_toml_string(&self) -> String {
        let body = toml::to_string(self).expect("a calibration serialises");
        format!(
            "# telehand operator calibration: theta_intended = fit.matrix * theta_estimated\n\
             # (hand frame; written by `teleopd calibrate`, read by master.calibration)\n{body}"
        )
    }

    /// Writes the file.
    pub fn write(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        std::fs::write(path, self.to_toml_string()).map_err(|error| IntentError::Io { path: path.to_path_buf(), error })
    }

    /// Checks that this calibration belongs to the glove and estimator it
    /// is about to be applied to; `origin` names the file.
    pub fn check_matches(&self, glove: &str, estimator: ContactModel, origin: &str) -> Result<()> {
        let err = |why: String| IntentError::Calibration { file: origin.to_string(), why };
        if self.glove != glove {
            return Err(err(format!("key `glove`: made for glove \"{}\", but the glove is \"{glove}\"", self.glove)));
        }
        if self.estimator != estimator {
            return Err(err(format!(
                "key `estimator`: made for the {:?} estimator, but master.estimator is {:?}",
                self.estimator, estimator
            )));
        }
        Ok(())
    }
}

/// The least-squares `M` with `target ≈ M · estimate` over the pairs, and
/// the RMS residual (rad). Fails when the estimates do not span all three
/// axes.
pub fn fit_matrix(pairs: &[(Vector3<f64>, Vector3<f64>)]) -> Result<(Matrix3<f64>, f64)> {
    let mut te = Matrix3::zeros();
    let mut ee = Matrix3::zeros();
    for (t, e) in pairs {
        te += t * e.transpose();
        ee += e * e.transpose();
    }
    let eigenvalues = ee.symmetric_eigen().eigenvalues;
    let (smin, smax) = (eigenvalues.min(), eigenvalues.max());
    if smin.is_nan() || smin <= 1e-6 * smax.max(1e-12) {
        return Err(IntentError::Config {
            what: "calibration",
            why: "the holds' estimates do not span all three axes (did the glove move?)".into(),
        });
    }
    let m = te * ee.try_inverse().expect("positive definite");
    let rms = (pairs.iter().map(|(t, e)| (t - m * e).norm_squared()).sum::<f64>() / pairs.len() as f64).sqrt();
    Ok((m, rms))
}

/// One prompt of the routine: from `start_s`, turn the object to `angle`
/// about `axis` (within `move_s`) and hold it for `hold_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prompt {
    /// Axis index (0 x, 1 y, 2 z), hand frame.
    pub axis: usize,
    /// The angle to turn to (rad), relative to the grasp.
    pub angle: f64,
    /// When the prompt is given (s from the block's start).
    pub start_s: f64,
    /// Time allowed for the move (s).
    pub move_s: f64,
    /// Time to hold the angle (s).
    pub hold_s: f64,
}

impl Prompt {
    /// The settled part of the hold, where the estimate is averaged: the
    /// hold's last `2/3` (s from the block's start).
    pub fn window(&self) -> (f64, f64) {
        let end = self.start_s + self.move_s + self.hold_s;
        (end - self.hold_s * 2.0 / 3.0, end)
    }
}

/// The guided routine: one block per axis, each starting from the grasp
/// (re-zeroed), turning to `+A`, back to 0, to `−A` and back to 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Routine {
    /// Angle `A` (rad).
    pub amplitude: f64,
    /// Still time at the start of a block (s).
    pub settle_s: f64,
    /// Time allowed per move (s).
    pub move_s: f64,
    /// Time to hold each angle (s).
    pub hold_s: f64,
}

impl Default for Routine {
    fn default() -> Self {
        Self { amplitude: 0.3, settle_s: 1.0, move_s: 2.0, hold_s: 1.5 }
    }
}

impl Routine {
    /// The prompts of the block for `axis` (hand frame index).
    pub fn block(&self, axis: usize) -> Vec<Prompt> {
        let step = self.move_s + self.hold_s;
        [self.amplitude, 0.0, -self.amplitude, 0.0]
            .iter()
            .enumerate()
            .map(|(i, &angle)| Prompt {
                axis,
                angle,
                start_s: self.settle_s + i as f64 * step,
                move_s: self.move_s,
                hold_s: self.hold_s,
            })
            .collect()
    }

    /// Length of one block (s).
    pub fn block_s(&self) -> f64 {
        self.settle_s + 4.0 * (self.move_s + self.hold_s)
    }

    /// Pairs (prompted change of rotation, change of the mean estimate) of
    /// one block from the estimates `(t, θ)` (t in s from the block start):
    /// the mean over each hold's settled window (and over the still start,
    /// prompted 0) taken one after the other, so a slow drift of the
    /// integrated estimate or an offset of the grasp does not bias the fit.
    pub fn pairs(&self, axis: usize, estimates: &[(f64, Vector3<f64>)]) -> Vec<(Vector3<f64>, Vector3<f64>)> {
        let mean_in = |a: f64, b: f64| -> Option<Vector3<f64>> {
            let inside: Vec<&Vector3<f64>> =
                estimates.iter().filter(|(t, _)| *t >= a && *t <= b).map(|(_, v)| v).collect();
            (!inside.is_empty()).then(|| inside.iter().copied().sum::<Vector3<f64>>() / inside.len() as f64)
        };
        let mut holds = Vec::new();
        if let Some(m) = mean_in(self.settle_s / 3.0, self.settle_s) {
            holds.push((0.0, m));
        }
        for p in self.block(axis) {
            let (a, b) = p.window();
            if let Some(m) = mean_in(a, b) {
                holds.push((p.angle, m));
            }
        }
        holds
            .windows(2)
            .map(|w| {
                let mut target = Vector3::zeros();
                target[axis] = w[1].0 - w[0].0;
                (target, w[1].1 - w[0].1)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fit_recovers_a_known_map_from_noisy_holds() {
        // A known map (gain and cross-talk) and small noise on the estimates.
        let truth = Matrix3::new(1.5, 0.1, 0.0, -0.05, 0.6, 0.02, 0.0, 0.2, 1.8);
        let inv = truth.try_inverse().unwrap();
        let mut pairs = Vec::new();
        let mut k = 0.0f64;
        for axis in 0..3 {
            for angle in [0.3, 0.0, -0.3, 0.0] {
                let mut t = Vector3::zeros();
                t[axis] = angle;
                k += 1.0;
                let noise = Vector3::new((k * 1.7).sin(), (k * 2.3).cos(), (k * 0.9).sin()) * 1e-4;
                pairs.push((t, inv * t + noise));
            }
        }
        let (m, rms) = fit_matrix(&pairs).unwrap();
        assert!((m - truth).abs().max() < 5e-3, "{m} vs {truth}");
        assert!(rms < 1e-3);
    }

    #[test]
    fn holds_on_one_axis_only_cannot_calibrate() {
        let pairs: Vec<_> =
            [0.3, -0.3].iter().map(|&a| (Vector3::new(a, 0.0, 0.0), Vector3::new(a, 0.0, 0.0))).collect();
        assert!(fit_matrix(&pairs).is_err());
    }
}
