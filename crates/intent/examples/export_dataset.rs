//! Generates the training dataset and writes it as safetensors, with the
//! intent estimator's θ beside the truth (see crates/glove/DATASET.md).
//!
//! `cargo run -p telehand-intent --release --example export_dataset -- --out data/dataset.safetensors`
//! Options: `--operators N` (12), `--seconds S` (16), `--repeats R` (1), `--seed X` (2024),
//! `--motion move-and-wait|sines|via-points` (move-and-wait), `--estimator glove|paper`
//! (glove: the daemon's default `master.estimator`), `--calibration FILE|none`
//! (`calibration/synthetic-steady.toml`: the daemon's default `master.calibration`).
//!
//! `theta_est` is what the daemon's master feeds its predictor with these
//! settings (the chosen contact model, calibrated, paper integration);
//! `theta_est_so3` the same with SO(3) integration; `theta_est_paper` the
//! paper's contact model, uncalibrated (the signal the models before issue 18
//! were trained on).

use std::path::PathBuf;

use nalgebra::{Matrix3, Vector3};
use telehand_glove::{DatasetSpec, MotionModel};
use telehand_intent::{Calibration, ContactModel, EstimatorConfig, Integration, IntentEstimator};

fn usage(why: &str) -> ! {
    eprintln!("export_dataset: {why}");
    eprintln!(
        "usage: export_dataset [--out F] [--operators N] [--seconds S] [--repeats R] [--seed X] \
         [--motion move-and-wait|sines|via-points] [--estimator glove|paper] [--calibration FILE|none]"
    );
    std::process::exit(2);
}

fn main() {
    let mut spec = DatasetSpec::default();
    let mut out = "data/dataset.safetensors".to_string();
    let mut contacts = ContactModel::Glove;
    let mut calibration = Some("calibration/synthetic-steady.toml".to_string());
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut val = || args.next().unwrap_or_else(|| usage(&format!("{a} needs a value")));
        let num = |v: String| v.parse().unwrap_or_else(|_| usage(&format!("{v:?} is not a number")));
        match a.as_str() {
            "--out" => out = val(),
            "--operators" => spec.operators = num(val()) as usize,
            "--seconds" => spec.duration_s = num(val()),
            "--repeats" => spec.repeats = num(val()) as usize,
            "--seed" => spec.seed = num(val()) as u64,
            "--motion" => {
                let v = val();
                spec.motion = MotionModel::by_name(&v).unwrap_or_else(|| usage(&format!("unknown motion {v:?}")));
            }
            "--estimator" => {
                contacts = match val().as_str() {
                    "glove" => ContactModel::Glove,
                    "paper" => ContactModel::Paper,
                    other => usage(&format!("unknown estimator {other:?}")),
                }
            }
            "--calibration" => calibration = Some(val()).filter(|v| v != "none" && !v.is_empty()),
            other => usage(&format!("unknown option {other:?}")),
        }
    }
    let glove = telehand_kinematics::Model::from_urdf_str(telehand_intent::GLOVE_URDF).expect("glove model");
    let matrix: Matrix3<f64> = match &calibration {
        None => Matrix3::identity(),
        Some(file) => {
            // As the daemon looks it up: the working directory, then the source tree.
            let mut path = PathBuf::from(file);
            if !path.exists() && path.is_relative() {
                path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join(file);
            }
            let c = Calibration::from_file(&path).unwrap_or_else(|e| usage(&e.to_string()));
            c.check_matches(&glove.name, contacts, &path.display().to_string())
                .unwrap_or_else(|e| usage(&e.to_string()));
            c.matrix()
        }
    };
    let seqs = spec.generate(|_| true).expect("generate");
    let mut extras = Vec::new();
    let runs = [
        ("theta_est", contacts, Integration::Paper, matrix),
        ("theta_est_so3", contacts, Integration::So3, matrix),
        ("theta_est_paper", ContactModel::Paper, Integration::Paper, Matrix3::identity()),
    ];
    for (name, contacts, integration, m) in runs {
        let v: Vec<Vec<[f64; 3]>> = seqs
            .iter()
            .map(|q| {
                let mut est =
                    IntentEstimator::dexmo_allegro(EstimatorConfig { integration, contacts, ..Default::default() })
                        .unwrap();
                est.set_calibration(m);
                q.samples.iter().map(|s| <[f64; 3]>::from(est.step(s).expect("valid").theta)).collect()
            })
            .collect();
        extras.push((name, v));
    }
    // Truth in the hand frame too (mirrored), for the predictor's targets.
    let binding = telehand_intent::Binding::dexmo_to_allegro();
    let hand_truth: Vec<Vec<[f64; 3]>> = seqs
        .iter()
        .map(|q| q.samples.iter().map(|s| binding.mirror_rotation(&Vector3::from(s.truth_rotation)).into()).collect())
        .collect();
    extras.push(("theta_true_hand", hand_truth));
    spec.write_safetensors(&out, &seqs, &extras).expect("write");
    let n = |s: telehand_glove::Split| seqs.iter().filter(|q| q.split == s).count();
    eprintln!(
        "wrote {out}: {} sequences (train {}, val {}, test {}) of {} samples, motion {}, estimator {:?}, calibration {}",
        seqs.len(),
        n(telehand_glove::Split::Train),
        n(telehand_glove::Split::Val),
        n(telehand_glove::Split::Test),
        seqs.first().map_or(0, |q| q.samples.len()),
        spec.motion.name(),
        contacts,
        calibration.as_deref().unwrap_or("none"),
    );
}
