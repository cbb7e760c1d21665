//! Estimation accuracy of the intent estimator against the synthetic
//! operator's ground truth, on unseen operators and objects (the test
//! split), single-axis rotations. Writes a markdown table.
//!
//! `cargo run -p telehand-intent --release --example accuracy -- --out docs/intent-accuracy.md`

use nalgebra::Vector3;
use telehand_glove::{Axis, DatasetSpec, ObjectSpec, Sequence, Split};
use telehand_intent::{Binding, ContactModel, EstimatorConfig, Integration, IntentEstimator, JitterConfig};

/// Estimated θ (hand frame) and true θ (mirrored into the hand frame,
/// relative to the first sample) per sample.
fn estimate(
    seq: &Sequence,
    variant: (Integration, ContactModel, JitterConfig),
) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
    let binding = Binding::dexmo_to_allegro();
    let (integration, contacts, jitter) = variant;
    let mut est =
        IntentEstimator::dexmo_allegro(EstimatorConfig { integration, contacts, jitter, ..Default::default() })
            .unwrap();
    let t0 = binding.mirror_rotation(&Vector3::from(seq.samples[0].truth_rotation));
    let mut e = Vec::with_capacity(seq.samples.len());
    let mut t = Vec::with_capacity(seq.samples.len());
    for s in &seq.samples {
        e.push(est.step(s).expect("synthetic samples are valid").theta);
        t.push(binding.mirror_rotation(&Vector3::from(s.truth_rotation)) - t0);
    }
    (e, t)
}

fn main() {
    let mut out = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = args.next(),
            _ => {
                eprintln!("usage: accuracy [--out FILE.md]");
                std::process::exit(2);
            }
        }
    }
    let spec = DatasetSpec::default();
    let train = spec.generate(|s| s == Split::Train).expect("generate train");
    let test = DatasetSpec { repeats: 3, ..spec.clone() }.generate(|s| s == Split::Test).expect("generate test");
    let objects = ObjectSpec::catalogue();
    let roster = spec.roster();
    let variants = [
        (Integration::Paper, ContactModel::Paper, JitterConfig::OFF),
        (Integration::So3, ContactModel::Paper, JitterConfig::OFF),
        (Integration::Paper, ContactModel::Glove, JitterConfig::OFF),
        (Integration::Paper, ContactModel::Glove, JitterConfig::TELEOPD),
    ];
    let names = ["paper", "SO(3)", "glove grasp", "glove grasp, filtered"];

    // Per-axis calibration gain, fitted on the TRAIN operators and objects
    // only: k = Σ e·t / Σ e² (through the origin).
    let mut gains = [[0.0f64; 3]; 4];
    for (v, &integ) in variants.iter().enumerate() {
        let mut num = [0.0; 3];
        let mut den = [0.0; 3];
        for seq in &train {
            let a = seq.axis.index();
            let (e, t) = estimate(seq, integ);
            for (ei, ti) in e.iter().zip(&t) {
                num[a] += ei[a] * ti[a];
                den[a] += ei[a] * ei[a];
            }
        }
        for a in 0..3 {
            gains[v][a] = num[a] / den[a];
        }
    }

    // Test: per object and axis, RMS error / amplitude, off-axis leakage,
    // and the raw (uncalibrated) correlation.
    let test_objects: Vec<usize> = (0..objects.len()).filter(|&j| Split::of_object(j) == Split::Test).collect();
    let mut rows = Vec::new();
    let mut overall = [[(0.0f64, 0.0f64); 3]; 4]; // (Σ err², Σ amp² · n)
    for &j in &test_objects {
        for axis in Axis::ALL {
            let a = axis.index();
            let seqs: Vec<&Sequence> = test.iter().filter(|s| s.object == j && s.axis == axis).collect();
            let mut cells = Vec::new();
            for (v, &integ) in variants.iter().enumerate() {
                let (mut se, mut n, mut amp, mut leak, mut corr_n, mut corr_e, mut corr_t) =
                    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
                for seq in &seqs {
                    let (e, t) = estimate(seq, integ);
                    let (lo, hi) = t.iter().fold((f64::MAX, f64::MIN), |(l, h), x| (l.min(x[a]), h.max(x[a])));
                    amp += hi - lo;
                    for (ei, ti) in e.iter().zip(&t) {
                        let d = gains[v][a] * ei[a] - ti[a];
                        se += d * d;
                        n += 1.0;
                        let off: f64 = (0..3).filter(|&b| b != a).map(|b| (gains[v][b] * ei[b]).powi(2)).sum();
                        leak += off;
                        corr_n += ei[a] * ti[a];
                        corr_e += ei[a] * ei[a];
                        corr_t += ti[a] * ti[a];
                    }
                }
                let amp = amp / seqs.len() as f64;
                let rms = (se / n).sqrt();
                overall[v][a].0 += se / n / (amp * amp);
                overall[v][a].1 += 1.0;
                cells.push((rms / amp, (leak / n).sqrt() / amp, corr_n / (corr_e * corr_t).sqrt()));
            }
            rows.push((objects[j].name(), axis.name(), seqs.len(), cells));
        }
    }

    let mut md = String::new();
    md.push_str("# Intent estimation accuracy (generated)\n\n");
    md.push_str(
        "Generated by `cargo run -p telehand-intent --release --example accuracy -- --out docs/intent-accuracy.md`.\n",
    );
    md.push_str(&format!(
        "Test split only: operators {} and objects {} never seen in training ({} sequences of {} s at {} Hz, \
         single-axis move-and-wait rotations). Truth is mirrored into the hand frame (rotation vectors are \
         pseudo-vectors: x and z change sign).\n\n",
        roster
            .iter()
            .enumerate()
            .filter(|(i, _)| Split::of_operator(*i, spec.operators) == Split::Test)
            .map(|(_, p)| format!("`{}`", p.name))
            .collect::<Vec<_>>()
            .join(", "),
        test_objects.iter().map(|&j| format!("`{}`", objects[j].name())).collect::<Vec<_>>().join(", "),
        test.len(),
        spec.duration_s,
        spec.rate_hz
    ));
    md.push_str("Calibration gain per axis (θ_true ≈ k · θ_est, least squares on the TRAIN split only):\n\n");
    md.push_str("| variant | k_x | k_y | k_z |\n|---|---|---|---|\n");
    for (v, name) in names.iter().enumerate() {
        md.push_str(&format!("| {name} | {:.3} | {:.3} | {:.3} |\n", gains[v][0], gains[v][1], gains[v][2]));
    }
    md.push_str(
        "\nPer test object and axis: **err** = RMS(k·θ_est − θ_true) / amplitude (amplitude = max − min of the \
         true angle, mean over the sequences); **leak** = RMS of the calibrated estimate on the two other axes / \
         amplitude; **corr** = correlation of the raw estimate with the truth on the task axis. *Filtered*: the \
         glove grasp behind the daemon's encoder jitter filter (`master.jitter_*`: 1 Hz still, speed gain 15, the rate low-passed at 3 Hz, above twice the speed floor, θ held while a still hand's output settles from the first sample).\n\n",
    );
    md.push_str(
        "| object | axis | seqs | paper err | paper leak | paper corr | SO(3) err | SO(3) leak | SO(3) corr | glove err | glove leak | glove corr | filtered err | filtered leak | filtered corr |\n",
    );
    md.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (obj, ax, n, c) in &rows {
        md.push_str(&format!("| {obj} | {ax} | {n} |"));
        for cell in c {
            md.push_str(&format!(" {:.3} | {:.3} | {:.3} |", cell.0, cell.1, cell.2));
        }
        md.push('\n');
    }
    md.push_str(
        "\nOverall per axis (RMS over the test objects of err):\n\n| variant | x | y | z |\n|---|---|---|---|\n",
    );
    for (v, name) in names.iter().enumerate() {
        let f = |a: usize| (overall[v][a].0 / overall[v][a].1).sqrt();
        md.push_str(&format!("| {name} | {:.3} | {:.3} | {:.3} |\n", f(0), f(1), f(2)));
    }
    print!("{md}");
    if let Some(path) = out {
        let commentary = std::fs::read_to_string("docs/intent-accuracy-notes.md").unwrap_or_default();
        std::fs::write(&path, format!("{md}\n{commentary}")).expect("write the table");
        eprintln!("wrote {path}");
    }
}
