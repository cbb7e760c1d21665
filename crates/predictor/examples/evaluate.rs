//! The results table: test MSE (rad²) of every Rust predictor per lookahead
//! on the glove dataset's test split (operators and objects never seen in
//! training), and trajectories for the plot.
//!
//!     cargo run -p telehand-predictor --release --example evaluate -- \
//!         --dataset data/dataset.safetensors --models models \
//!         --out docs/predictor-results.md --csv docs/predictor-trajectories.csv
//!
//! `python -m telehand_train.evaluate` runs this and draws the plot.
//! Signal: `theta_est` of each sequence's rotation axis (what the daemon
//! feeds the predictor); the target is the same signal m samples later.
//! For each m the errors are taken at every t with r-1 <= t <= T-1-m, the
//! same t for every predictor. The baselines' parameters (constant-velocity
//! window k, Kalman noises) are picked on the validation split.

use std::fmt::Write as _;
use std::path::PathBuf;

use safetensors::{Dtype, SafeTensors};
use telehand_predictor::{AttentionCnn, ConstantVelocity, Hold, Kalman, KalmanConfig, Lstm, Predictor};

const MS: [usize; 12] = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 15, 20];
const R: usize = 20;
const DT_NS: u64 = 10_000_000;

struct Series {
    theta: Vec<f64>,
    axis: usize,
}

fn load_split(st: &SafeTensors, split: &str, signal: &str) -> Vec<Series> {
    let v = st.tensor(&format!("{split}/{signal}")).unwrap_or_else(|e| panic!("{split}/{signal}: {e}"));
    assert_eq!(v.dtype(), Dtype::F32);
    let (n, t, c) = (v.shape()[0], v.shape()[1], v.shape()[2]);
    let data: Vec<f32> = v.data().chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    let ax = st.tensor(&format!("{split}/axis")).expect("axis");
    let axes: Vec<i32> = ax.data().chunks_exact(4).map(|b| i32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    (0..n)
        .map(|k| {
            let a = axes[k] as usize;
            Series { theta: (0..t).map(|i| data[(k * t + i) * c + a] as f64).collect(), axis: a }
        })
        .collect()
}

/// Sum of squared errors and counts per entry of MS (and per axis).
#[derive(Clone, Default)]
struct Acc {
    sse: [[f64; MS.len()]; 3],
    n: [[u64; MS.len()]; 3],
}

impl Acc {
    fn mse(&self, j: usize) -> f64 {
        let s: f64 = (0..3).map(|a| self.sse[a][j]).sum();
        let n: u64 = (0..3).map(|a| self.n[a][j]).sum();
        s / n as f64
    }
    fn mse_axis(&self, a: usize, j: usize) -> f64 {
        self.sse[a][j] / self.n[a][j] as f64
    }
    fn mean_mse(&self) -> f64 {
        (0..MS.len()).map(|j| self.mse(j)).sum::<f64>() / MS.len() as f64
    }
}

/// Runs `p` over every series; `pred[k][j]` for series `keep` (trajectory) is returned.
fn run(p: &mut dyn Predictor, data: &[Series], keep: Option<usize>) -> (Acc, Vec<[f64; MS.len()]>) {
    let mut acc = Acc::default();
    let mut traj = Vec::new();
    for (k, s) in data.iter().enumerate() {
        p.reset();
        let t_len = s.theta.len();
        let mut rows = Vec::new();
        for (t, &x) in s.theta.iter().enumerate() {
            p.push(t as u64 * DT_NS, x).expect("finite dataset");
            let mut row = [f64::NAN; MS.len()];
            if t + 1 >= R {
                for (j, &m) in MS.iter().enumerate() {
                    if t + m < t_len {
                        let y = p.predict(m).expect("window full");
                        let e = y - s.theta[t + m];
                        acc.sse[s.axis][j] += e * e;
                        acc.n[s.axis][j] += 1;
                        row[j] = y;
                    }
                }
            }
            rows.push(row);
        }
        if keep == Some(k) {
            traj = rows;
        }
    }
    (acc, traj)
}

fn main() {
    let mut dataset = PathBuf::from("data/dataset.safetensors");
    let mut models = PathBuf::from("models");
    let mut out = PathBuf::from("docs/predictor-results.md");
    let mut csv = PathBuf::from("docs/predictor-trajectories.csv");
    let mut signal = "theta_est".to_string();
    let mut show = 0usize;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut val = || args.next().expect("a value");
        match a.as_str() {
            "--dataset" => dataset = val().into(),
            "--models" => models = val().into(),
            "--out" => out = val().into(),
            "--csv" => csv = val().into(),
            "--signal" => signal = val(),
            "--show" => show = val().parse().expect("a sequence index"),
            _ => {
                eprintln!(
                    "usage: evaluate [--dataset F] [--models DIR] [--out MD] [--csv CSV] [--signal S] [--show K]"
                );
                std::process::exit(2);
            }
        }
    }
    let bytes = std::fs::read(&dataset).unwrap_or_else(|e| panic!("{}: {e}", dataset.display()));
    let st = SafeTensors::deserialize(&bytes).expect("dataset");
    let val = load_split(&st, "val", &signal);
    let test = load_split(&st, "test", &signal);

    // baselines tuned on validation
    let mut best_k = (f64::INFINITY, 2);
    for k in [2, 3, 4, 6, 8, 12, 16] {
        let e = run(&mut ConstantVelocity::new(k, 20).unwrap(), &val, None).0.mean_mse();
        if e < best_k.0 {
            best_k = (e, k);
        }
    }
    let mut best_q = (f64::INFINITY, KalmanConfig::default());
    for q in [1e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4] {
        for r in [1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3] {
            let cfg = KalmanConfig { process_noise: q, measurement_noise: r, ..KalmanConfig::default() };
            let e = run(&mut Kalman::new(cfg).unwrap(), &val, None).0.mean_mse();
            if e < best_q.0 {
                best_q = (e, cfg);
            }
        }
    }

    let cnn = AttentionCnn::from_file(models.join("attention_cnn.safetensors")).expect("attention-CNN");
    let lstm = Lstm::from_file(models.join("lstm.safetensors")).expect("LSTM");
    let cnn_cfg = cnn.meta().raw["config"].clone();
    let lstm_cfg = lstm.meta().raw["config"].clone();
    let mut preds: Vec<(String, Box<dyn Predictor>)> = vec![
        ("attention-CNN".into(), Box::new(cnn)),
        ("LSTM".into(), Box::new(lstm)),
        (format!("constant velocity (k = {})", best_k.1), Box::new(ConstantVelocity::new(best_k.1, 20).unwrap())),
        ("constant velocity (k = 2)".into(), Box::new(ConstantVelocity::new(2, 20).unwrap())),
        (
            format!("Kalman CA (q = {:e}, r = {:e})", best_q.1.process_noise, best_q.1.measurement_noise),
            Box::new(Kalman::new(best_q.1).unwrap()),
        ),
        ("hold".into(), Box::new(Hold::new(20))),
    ];
    if best_k.1 == 2 {
        preds.remove(3);
    }
    let mut results = Vec::new();
    let mut trajs = Vec::new();
    for (name, p) in &mut preds {
        let (acc, traj) = run(&mut **p, &test, Some(show));
        results.push((name.clone(), acc));
        // one trajectory per kind (the tuned constant velocity, not k = 2)
        if !trajs.iter().any(|(n, _)| *n == p.name()) {
            trajs.push((p.name(), traj));
        }
    }

    let mut md = String::new();
    let n_test = test.len();
    let samples: u64 = (0..3).map(|a| results[0].1.n[a][0]).sum();
    writeln!(md, "# Predictor results\n").unwrap();
    writeln!(
        md,
        "Test MSE (rad²) of the Rust predictors on the glove dataset's test split: {n_test} sequences of \
         operators and objects never seen in training, signal `{signal}` of each sequence's rotation axis, \
         target the same signal m samples (m × 10 ms) ahead; {samples} windows at m = 1.\n"
    )
    .unwrap();
    writeln!(
        md,
        "Made by `PYTHONPATH=python .venv/bin/python -m telehand_train.evaluate --dataset {}` (which runs \
         `cargo run -p telehand-predictor --release --example evaluate` and draws the plot); dataset from \
         `cargo run -p telehand-intent --release --example export_dataset -- --out {}` (defaults: 12 operators, seed 2024).\n",
        dataset.display(),
        dataset.display()
    )
    .unwrap();
    write!(md, "| model |").unwrap();
    MS.iter().for_each(|m| write!(md, " m={m} |").unwrap());
    writeln!(md).unwrap();
    write!(md, "|---|").unwrap();
    MS.iter().for_each(|_| write!(md, "---:|").unwrap());
    writeln!(md).unwrap();
    for (name, acc) in &results {
        write!(md, "| {name} |").unwrap();
        (0..MS.len()).for_each(|j| write!(md, " {:.3e} |", acc.mse(j)).unwrap());
        writeln!(md).unwrap();
    }
    let imp = |a: &Acc, b: &Acc, j: usize| 100.0 * (1.0 - a.mse(j) / b.mse(j));
    writeln!(
        md,
        "\nImprovement of the attention-CNN in test MSE (100 · (1 − MSE_cnn / MSE_other), %; negative: worse):\n"
    )
    .unwrap();
    write!(md, "| over |").unwrap();
    MS.iter().for_each(|m| write!(md, " m={m} |").unwrap());
    writeln!(md).unwrap();
    write!(md, "|---|").unwrap();
    MS.iter().for_each(|_| write!(md, "---:|").unwrap());
    writeln!(md).unwrap();
    for (name, acc) in results.iter().skip(1) {
        write!(md, "| {name} |").unwrap();
        (0..MS.len()).for_each(|j| write!(md, " {:.1} |", imp(&results[0].1, acc, j)).unwrap());
        writeln!(md).unwrap();
    }
    let range = |k: usize| {
        let v: Vec<f64> = (0..MS.len()).map(|j| imp(&results[0].1, &results[k].1, j)).collect();
        (v.iter().cloned().fold(f64::INFINITY, f64::min), v.iter().cloned().fold(f64::NEG_INFINITY, f64::max))
    };
    writeln!(md, "\nHeadline (range over m = 1..10, 15, 20): the attention-CNN's test MSE is").unwrap();
    for (k, (name, _)) in results.iter().enumerate().skip(1) {
        let (lo, hi) = range(k);
        writeln!(md, "- {lo:.1} % to {hi:.1} % lower than {name};").unwrap();
    }
    writeln!(md, "\n(The paper reports 97.3-98.7 % over its LSTM; positive numbers mean the attention-CNN is better.)")
        .unwrap();
    writeln!(md, "\nTest MSE (rad²) per rotation axis at m = 10:\n\n| model | x | y | z |\n|---|---:|---:|---:|")
        .unwrap();
    let j10 = MS.iter().position(|&m| m == 10).unwrap();
    for (name, acc) in &results {
        writeln!(
            md,
            "| {name} | {:.3e} | {:.3e} | {:.3e} |",
            acc.mse_axis(0, j10),
            acc.mse_axis(1, j10),
            acc.mse_axis(2, j10)
        )
        .unwrap();
    }
    writeln!(md, "\nModels: attention-CNN `{cnn_cfg}`; LSTM `{lstm_cfg}` (see `models/README.md`).").unwrap();
    writeln!(
        md,
        "Baselines tuned on the validation split (mean MSE over the 12 lookaheads): constant-velocity window k ∈ {{2,3,4,6,8,12,16}} → k = {}; \
         Kalman process noise q ∈ {{1e-10..1e-4}} (decades) × measurement noise r ∈ {{1e-8..1e-3}} (decades) → q = {:e}, r = {:e}.",
        best_k.1, best_q.1.process_noise, best_q.1.measurement_noise
    )
    .unwrap();
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).unwrap();
    }
    std::fs::write(&out, &md).unwrap();

    // trajectories of test sequence `show`: predictions made at t, placed at t + m
    let s = &test[show];
    let mut c = String::from("t_s,truth");
    for (pname, _) in &trajs {
        for m in [1, 5, 10, 20] {
            write!(c, ",{pname}@{m}").unwrap();
        }
    }
    c.push('\n');
    for i in 0..s.theta.len() {
        write!(c, "{:.2},{:.6}", i as f64 * 0.01, s.theta[i]).unwrap();
        for (_, traj) in &trajs {
            for m in [1usize, 5, 10, 20] {
                let j = MS.iter().position(|&x| x == m).unwrap();
                let v = if i >= m { traj[i - m][j] } else { f64::NAN };
                if v.is_finite() { write!(c, ",{v:.6}").unwrap() } else { c.push(',') }
            }
        }
        c.push('\n');
    }
    std::fs::write(&csv, c).unwrap();
    print!("{md}");
    eprintln!("wrote {} and {}", out.display(), csv.display());
}
