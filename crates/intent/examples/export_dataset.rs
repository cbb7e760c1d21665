//! Generates the training dataset and writes it as safetensors, with the
//! intent estimator's θ beside the truth (see crates/glove/DATASET.md).
//!
//! `cargo run -p telehand-intent --release --example export_dataset -- --out data/dataset.safetensors`
//! Options: `--operators N` (12), `--seconds S` (16), `--repeats R` (1), `--seed X` (2024).

use nalgebra::Vector3;
use telehand_glove::DatasetSpec;
use telehand_intent::{EstimatorConfig, Integration, IntentEstimator};

fn main() {
    let mut spec = DatasetSpec::default();
    let mut out = "data/dataset.safetensors".to_string();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut val = || args.next().expect("a value");
        match a.as_str() {
            "--out" => out = val(),
            "--operators" => spec.operators = val().parse().expect("a number"),
            "--seconds" => spec.duration_s = val().parse().expect("a number"),
            "--repeats" => spec.repeats = val().parse().expect("a number"),
            "--seed" => spec.seed = val().parse().expect("a number"),
            _ => {
                eprintln!("usage: export_dataset [--out F] [--operators N] [--seconds S] [--repeats R] [--seed X]");
                std::process::exit(2);
            }
        }
    }
    let seqs = spec.generate(|_| true).expect("generate");
    let mut extras = Vec::new();
    for (name, integration) in [("theta_est", Integration::Paper), ("theta_est_so3", Integration::So3)] {
        let v: Vec<Vec<[f64; 3]>> = seqs
            .iter()
            .map(|q| {
                let mut est =
                    IntentEstimator::dexmo_allegro(EstimatorConfig { integration, ..Default::default() }).unwrap();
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
        "wrote {out}: {} sequences (train {}, val {}, test {}) of {} samples",
        seqs.len(),
        n(telehand_glove::Split::Train),
        n(telehand_glove::Split::Val),
        n(telehand_glove::Split::Test),
        seqs.first().map_or(0, |q| q.samples.len())
    );
}
