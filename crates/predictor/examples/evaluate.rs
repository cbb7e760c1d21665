//! The results page: test MSE (rad²) of every Rust predictor per lookahead,
//! on the test split of the training motion families (operators and
//! objects never seen in training) and on a held-out motion family never
//! trained on, with mean ± standard deviation over the seeds of each
//! training protocol; trajectories for the plot.
//!
//!     cargo run -p telehand-predictor --release --example evaluate -- \
//!         --dataset data/dataset.safetensors data/dataset-sines.safetensors \
//!         --heldout data/dataset-via-points.safetensors --models models --runs models/runs \
//!         --out docs/predictor-results.md --csv docs/predictor-trajectories.csv
//!
//! `python -m telehand_train.evaluate` runs this and draws the plot.
//! Every predictor is fed `theta_est` of all three axes, as the daemon
//! feeds it (a three-channel model: one pass for the three; a baseline or a
//! one-channel model: one per axis), and scored on each sequence's rotation
//! axis; the target is the same signal m samples later.
//! For each m the errors are taken at every t with r-1 <= t <= T-1-m, the
//! same t for every predictor. The baselines (constant-velocity window k,
//! Kalman noises) are tuned on the validation split of the training
//! families, separately for every lookahead m.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use safetensors::{Dtype, SafeTensors};
use telehand_predictor::{
    AttentionCnn, ConstantVelocity, Hold, IntentPredictor, Kalman, KalmanConfig, Predictor, load_intent_predictor,
};

const MS: [usize; 14] = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 15, 20, 30, 40];
/// The largest lookahead (the trained horizon).
const MAX_M: usize = 40;
/// The lookaheads of the trajectory plot.
const SHOW_MS: [usize; 4] = [1, 10, 20, 40];
const NM: usize = MS.len();
const R: usize = 20;
const DT_NS: u64 = 10_000_000;
const CV_KS: [usize; 7] = [2, 3, 4, 6, 8, 12, 16];

struct Series {
    /// θ of the three axes.
    theta: Vec<[f64; 3]>,
    /// The rotation axis (the one scored).
    axis: usize,
}

fn load_split(path: &Path, split: &str, signal: &str) -> (Vec<Series>, String) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let st = SafeTensors::deserialize(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let motion = SafeTensors::read_metadata(&bytes)
        .ok()
        .and_then(|(_, m)| m.metadata().as_ref().and_then(|m| m.get("motion").cloned()))
        .unwrap_or_else(|| "move-and-wait".into());
    let v =
        st.tensor(&format!("{split}/{signal}")).unwrap_or_else(|e| panic!("{}: {split}/{signal}: {e}", path.display()));
    assert_eq!(v.dtype(), Dtype::F32);
    let (n, t, c) = (v.shape()[0], v.shape()[1], v.shape()[2]);
    let data: Vec<f32> = v.data().chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    let ax = st.tensor(&format!("{split}/axis")).expect("axis");
    let axes: Vec<i32> = ax.data().chunks_exact(4).map(|b| i32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    let series = (0..n)
        .map(|k| {
            let a = axes[k] as usize;
            assert_eq!(c, 3, "{}: θ of three axes", path.display());
            let at = |i: usize, j: usize| data[(k * t + i) * c + j] as f64;
            Series { theta: (0..t).map(|i| [at(i, 0), at(i, 1), at(i, 2)]).collect(), axis: a }
        })
        .collect();
    (series, motion)
}

/// Sum of squared errors and counts per entry of MS (and per axis).
#[derive(Clone, Default)]
struct Acc {
    sse: [[f64; NM]; 3],
    n: [[u64; NM]; 3],
}

impl Acc {
    fn mse(&self, j: usize) -> f64 {
        let s: f64 = (0..3).map(|a| self.sse[a][j]).sum();
        let n: u64 = (0..3).map(|a| self.n[a][j]).sum();
        s / n as f64
    }
    fn all(&self) -> [f64; NM] {
        std::array::from_fn(|j| self.mse(j))
    }
}

/// What is run: a per-axis predictor on the rotation axis alone (the
/// baselines: the other axes would not change its predictions), or a
/// predictor of the three axes fed all three (the models, as the daemon runs them).
enum Runner {
    Axis(Box<dyn Predictor>),
    Intent(Box<dyn IntentPredictor + Send>),
}

impl Runner {
    fn reset(&mut self) {
        match self {
            Runner::Axis(p) => p.reset(),
            Runner::Intent(p) => p.reset(),
        }
    }
    fn push(&mut self, t_ns: u64, theta: [f64; 3], axis: usize) {
        match self {
            Runner::Axis(p) => p.push(t_ns, theta[axis]),
            Runner::Intent(p) => p.push(t_ns, theta),
        }
        .expect("finite dataset")
    }
    /// θ̂(t+m) of `axis`; NaN past the predictor's horizon.
    fn predict(&mut self, m: usize, axis: usize) -> f64 {
        let max = match self {
            Runner::Axis(p) => p.max_lookahead(),
            Runner::Intent(p) => p.max_lookahead(),
        };
        if m > max {
            return f64::NAN;
        }
        match self {
            Runner::Axis(p) => p.predict(m),
            Runner::Intent(p) => p.predict(m).map(|v| v[axis]),
        }
        .expect("window full")
    }
    fn name(&self) -> &'static str {
        match self {
            Runner::Axis(p) => p.name(),
            Runner::Intent(p) => p.name(),
        }
    }
}

fn model(path: &Path) -> Runner {
    Runner::Intent(load_intent_predictor(path).unwrap_or_else(|e| panic!("{e}")))
}

/// Runs `p` over every series; the predictions of series `keep` (trajectory) are returned.
fn run(p: &mut Runner, data: &[Series], keep: Option<usize>) -> (Acc, Vec<[f64; NM]>) {
    let mut acc = Acc::default();
    let mut traj = Vec::new();
    for (k, s) in data.iter().enumerate() {
        p.reset();
        let t_len = s.theta.len();
        let mut rows = Vec::new();
        for (t, &x) in s.theta.iter().enumerate() {
            p.push(t as u64 * DT_NS, x, s.axis);
            let mut row = [f64::NAN; NM];
            if t + 1 >= R {
                for (j, &m) in MS.iter().enumerate() {
                    if t + m < t_len {
                        let y = p.predict(m, s.axis);
                        let e = y - s.theta[t + m][s.axis];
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

/// A baseline with one parameter per lookahead, picked on validation.
struct Tuned {
    name: String,
    /// The parameter chosen per entry of MS (for the page).
    choice: [String; NM],
    make: Vec<Box<dyn Fn() -> Runner>>,
    idx: [usize; NM],
}

impl Tuned {
    /// Test MSE per m: each m from its own chosen candidate.
    fn test(&self, data: &[Series]) -> [f64; NM] {
        let mut cache: BTreeMap<usize, [f64; NM]> = BTreeMap::new();
        std::array::from_fn(|j| {
            let i = self.idx[j];
            cache.entry(i).or_insert_with(|| run(&mut (self.make[i])(), data, None).0.all())[j]
        })
    }
}

fn tune(name: &str, candidates: Vec<(String, Box<dyn Fn() -> Runner>)>, val: &[Series]) -> Tuned {
    let scores: Vec<[f64; NM]> = candidates.iter().map(|(_, f)| run(&mut f(), val, None).0.all()).collect();
    let idx: [usize; NM] = std::array::from_fn(|j| {
        (0..scores.len()).min_by(|&a, &b| scores[a][j].total_cmp(&scores[b][j])).expect("candidates")
    });
    let choice = std::array::from_fn(|j| candidates[idx[j]].0.clone());
    Tuned { name: name.into(), choice, make: candidates.into_iter().map(|(_, f)| f).collect(), idx }
}

/// Mean and (sample) standard deviation.
fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let s = if v.len() > 1 { (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() } else { 0.0 };
    (m, s)
}

/// One trained protocol's seeds of one architecture.
struct Runs {
    label: String,
    files: Vec<PathBuf>,
    summary: String,
}

fn find_runs(dir: &Path) -> Vec<Runs> {
    let mut out = Vec::new();
    for proto in ["tuned", "tuned-long", "paper"] {
        for (arch, label) in [("attention_cnn", "attention-CNN"), ("lstm", "LSTM")] {
            let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join(proto))
                .into_iter()
                .flatten()
                .flatten()
                .map(|e| e.path())
                .filter(|p| {
                    let n = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
                    n.starts_with(&format!("{arch}-s")) && n.ends_with(".safetensors")
                })
                .collect();
            files.sort();
            if files.is_empty() {
                continue;
            }
            let summary = files
                .iter()
                .map(|f| {
                    let j = f.with_file_name(f.file_stem().unwrap().to_str().unwrap().to_string() + "_training.json");
                    let v: serde_json::Value = std::fs::read_to_string(&j)
                        .ok()
                        .and_then(|t| serde_json::from_str(&t).ok())
                        .unwrap_or_default();
                    format!(
                        "seed {}: {} epochs ({}), {:.0} s",
                        v["seed"],
                        v.get("epochs").unwrap_or(&v["epochs_run"]),
                        v["stopped"].as_str().unwrap_or("?"),
                        v["seconds_total"].as_f64().unwrap_or(f64::NAN)
                    )
                })
                .collect::<Vec<_>>()
                .join("; ");
            out.push(Runs { label: format!("{label} ({proto})"), files, summary });
        }
    }
    out
}

fn header(md: &mut String, first: &str) {
    write!(md, "| {first} |").unwrap();
    MS.iter().for_each(|m| write!(md, " m={m} |").unwrap());
    write!(md, "\n|---|").unwrap();
    MS.iter().for_each(|_| write!(md, "---:|").unwrap());
    writeln!(md).unwrap();
}

struct Section {
    title: String,
    /// (label, per-seed MSE rows)
    learned: Vec<(String, Vec<[f64; NM]>)>,
    baselines: Vec<(String, [f64; NM])>,
    best: [f64; NM],
    best_name: [String; NM],
}

fn section(md: &mut String, s: &Section, checks: &mut Vec<String>) {
    writeln!(md, "\n## {}\n", s.title).unwrap();
    writeln!(md, "Test MSE (rad²); learned models: mean ± standard deviation over their seeds.\n").unwrap();
    header(md, "model");
    for (label, rows) in &s.learned {
        write!(md, "| {label} |").unwrap();
        for j in 0..NM {
            let (m, sd) = mean_std(&rows.iter().map(|r| r[j]).collect::<Vec<_>>());
            if m.is_nan() {
                write!(md, " – |")
            } else if rows.len() > 1 {
                write!(md, " {m:.3e} ± {sd:.1e} |")
            } else {
                write!(md, " {m:.3e} |")
            }
            .unwrap();
        }
        writeln!(md).unwrap();
    }
    for (label, row) in &s.baselines {
        write!(md, "| {label} |").unwrap();
        row.iter().for_each(|v| write!(md, " {v:.3e} |").unwrap());
        writeln!(md).unwrap();
    }
    write!(md, "| best simple baseline (lowest test MSE of the three) |").unwrap();
    s.best.iter().for_each(|v| write!(md, " {v:.3e} |").unwrap());
    writeln!(md).unwrap();
    write!(md, "| (which) |").unwrap();
    s.best_name.iter().for_each(|v| write!(md, " {v} |").unwrap());
    writeln!(md).unwrap();

    writeln!(
        md,
        "\nImprovement in test MSE, 100 · (1 − MSE_model / MSE_other) %, mean ± standard deviation over seeds \
         (positive: the model is better):\n"
    )
    .unwrap();
    header(md, "model over");
    let imp = |rows: &[[f64; NM]], other: &dyn Fn(usize, usize) -> f64, j: usize| {
        mean_std(&rows.iter().enumerate().map(|(i, r)| 100.0 * (1.0 - r[j] / other(i, j))).collect::<Vec<_>>())
    };
    for (label, rows) in &s.learned {
        write!(md, "| {label} over the best simple baseline |").unwrap();
        let mut worst = (f64::INFINITY, 0);
        let mut ok = true;
        for j in 0..NM {
            let (m, sd) = imp(rows, &|_, j| s.best[j], j);
            if m.is_nan() {
                write!(md, " – |").unwrap();
                continue;
            }
            // the claim is checked on every seed, not on the mean
            let min_seed = rows.iter().map(|r| 100.0 * (1.0 - r[j] / s.best[j])).fold(f64::INFINITY, f64::min);
            let need = if MS[j] >= 3 { 30.0 } else { 0.0 };
            ok &= min_seed >= need;
            if min_seed - need < worst.0 {
                worst = (min_seed - need, MS[j]);
            }
            write!(md, " {m:.1} ± {sd:.1} |").unwrap();
        }
        writeln!(md).unwrap();
        if label.contains("per-axis") {
            continue; // a horizon of 20: the claim is for the shipped models
        }
        checks.push(format!(
            "{}: {label}: {} (every seed ≥ 30 % below the best simple baseline at every m ≥ 3 and no worse at m = 1, 2; \
             tightest: m = {}, {:+.1} points from the bar)",
            s.title,
            if ok { "**met**" } else { "**not met**" },
            worst.1,
            worst.0
        ));
    }
    // attention-CNN over LSTM, paired by seed, per protocol
    for (label, rows) in &s.learned {
        if !label.starts_with("attention-CNN (") {
            continue;
        }
        let proto = label.trim_start_matches("attention-CNN ");
        if let Some((_, lstm)) = s.learned.iter().find(|(l, _)| l == &format!("LSTM {proto}")) {
            let n = rows.len().min(lstm.len());
            write!(md, "| {label} over LSTM {proto} (seed by seed) |").unwrap();
            for j in 0..NM {
                let (m, sd) = imp(&rows[..n], &|i, j| lstm[i][j], j);
                if m.is_nan() {
                    write!(md, " – |").unwrap(); // past a per-axis model's horizon
                } else {
                    write!(md, " {m:.1} ± {sd:.1} |").unwrap();
                }
            }
            writeln!(md).unwrap();
        }
    }
}

fn main() {
    let mut datasets: Vec<PathBuf> = Vec::new();
    let mut heldout: Vec<PathBuf> = Vec::new();
    let mut models = PathBuf::from("models");
    let mut runs_dir = PathBuf::from("models/runs");
    let mut out = PathBuf::from("docs/predictor-results.md");
    let mut csv = PathBuf::from("docs/predictor-trajectories.csv");
    let mut signal = "theta_est".to_string();
    let mut show = 0usize;
    let mut args = std::env::args().skip(1).peekable();
    while let Some(a) = args.next() {
        let mut val = || args.next().expect("a value");
        match a.as_str() {
            "--dataset" | "--heldout" => {
                let list = if a == "--dataset" { &mut datasets } else { &mut heldout };
                list.push(val().into());
                while let Some(p) = args.next_if(|p| !p.starts_with("--")) {
                    list.push(p.into());
                }
            }
            "--models" => models = val().into(),
            "--runs" => runs_dir = val().into(),
            "--out" => out = val().into(),
            "--csv" => csv = val().into(),
            "--signal" => signal = val(),
            "--show" => show = val().parse().expect("a sequence index"),
            _ => {
                eprintln!(
                    "usage: evaluate [--dataset F..] [--heldout F..] [--models DIR] [--runs DIR] [--out MD] [--csv CSV] \
                     [--signal S] [--show K]"
                );
                std::process::exit(2);
            }
        }
    }
    if datasets.is_empty() {
        datasets.push("data/dataset.safetensors".into());
    }
    let load = |files: &[PathBuf], split: &str| {
        let mut all = Vec::new();
        let mut motions = Vec::new();
        for f in files {
            let (s, m) = load_split(f, split, &signal);
            all.extend(s);
            motions.push(m);
        }
        (all, motions.join(" + "))
    };
    let (val, _) = load(&datasets, "val");
    let (test, fam) = load(&datasets, "test");
    let held = (!heldout.is_empty()).then(|| load(&heldout, "test"));

    // baselines, tuned per lookahead on validation
    let hold = tune("hold", vec![("-".into(), Box::new(|| Runner::Axis(Box::new(Hold::new(MAX_M)))))], &val);
    let cv = tune(
        "constant velocity",
        CV_KS
            .iter()
            .map(|&k| {
                (
                    format!("k={k}"),
                    Box::new(move || Runner::Axis(Box::new(ConstantVelocity::new(k, MAX_M).unwrap())))
                        as Box<dyn Fn() -> Runner>,
                )
            })
            .collect(),
        &val,
    );
    let mut kal = Vec::new();
    for q in [1e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-4] {
        for r in [1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2] {
            let cfg = KalmanConfig {
                process_noise: q,
                measurement_noise: r,
                max_lookahead: MAX_M,
                ..KalmanConfig::default()
            };
            kal.push((
                format!("q={q:e} r={r:e}"),
                Box::new(move || Runner::Axis(Box::new(Kalman::new(cfg).unwrap()))) as Box<dyn Fn() -> Runner>,
            ));
        }
    }
    let kalman = tune("Kalman CA", kal, &val);
    let tuned = [hold, cv, kalman];

    let runs = find_runs(&runs_dir);
    let mut shipped = vec![
        ("attention-CNN (shipped)", models.join("attention_cnn.safetensors")),
        ("LSTM (shipped)", models.join("lstm.safetensors")),
    ];
    // the one-channel models the three-axis ones replaced, where present
    for (label, file) in [("attention-CNN (per-axis, m ≤ 20)", "attention_cnn"), ("LSTM (per-axis, m ≤ 20)", "lstm")]
    {
        let f = models.join("per-axis").join(format!("{file}.safetensors"));
        if f.exists() {
            shipped.push((label, f));
        }
    }
    let mut checks = Vec::new();
    let mut md = String::new();
    writeln!(md, "# Predictor results\n").unwrap();
    let mut trajs: Vec<(&'static str, Vec<[f64; NM]>)> = Vec::new();
    let mut sections = vec![(format!("Test split, training families ({fam})"), &test)];
    if let Some((h, hf)) = &held {
        sections.push((format!("Held-out motion family ({hf}, never trained on), test split"), h));
    }
    let mut first = true;
    let mut body = String::new();
    for (title, data) in sections {
        let mut learned = Vec::new();
        for r in &runs {
            let rows = r.files.iter().map(|f| run(&mut model(f), data, None).0.all()).collect();
            learned.push((r.label.clone(), rows));
        }
        for (label, file) in &shipped {
            let mut p = model(file);
            let (acc, traj) = run(&mut p, data, Some(show));
            if first && !label.contains("per-axis") {
                trajs.push((p.name(), traj));
            }
            learned.push((label.to_string(), vec![acc.all()]));
        }
        let baselines: Vec<(String, [f64; NM])> = tuned.iter().map(|t| (t.name.clone(), t.test(data))).collect();
        if first {
            for t in &tuned[1..] {
                let mut p = (t.make[t.idx[MS.iter().position(|&m| m == 10).unwrap()]])();
                trajs.push((p.name(), run(&mut p, data, Some(show)).1));
            }
        }
        let best: [f64; NM] = std::array::from_fn(|j| baselines.iter().map(|b| b.1[j]).fold(f64::INFINITY, f64::min));
        let best_name = std::array::from_fn(|j| {
            baselines.iter().min_by(|a, b| a.1[j].total_cmp(&b.1[j])).map(|b| b.0.clone()).unwrap_or_default()
        });
        let n_seq = data.len();
        writeln!(body, "\n<!-- {n_seq} sequences -->").unwrap();
        section(&mut body, &Section { title, learned, baselines, best, best_name }, &mut checks);
        first = false;
    }

    writeln!(
        md,
        "Test MSE (rad²) of the Rust predictors (what the daemon runs), fed signal `{signal}` of the three axes \
         (the intent estimator's θ as the daemon's master computes it, see `crates/glove/DATASET.md`; the \
         three-channel models run one pass for the three) and scored on each sequence's rotation axis, target \
         the same signal m samples (m × 10 ms) ahead. Test split: operators and objects never seen in \
         training. Held-out family: a model of human motion no training sequence follows.\n"
    )
    .unwrap();
    writeln!(
        md,
        "Made by `PYTHONPATH=python .venv/bin/python -m telehand_train.evaluate` (which runs `cargo run -p \
         telehand-predictor --release --example evaluate -- --dataset {} --heldout {}` and draws the plot); \
         datasets from `cargo run -p telehand-intent --release --example export_dataset -- --motion M --out F` \
         (defaults: 12 operators, seed 2024, the daemon's estimator and calibration); models from \
         `scripts/train-predictors.sh`.\n",
        datasets.iter().map(|d| d.display().to_string()).collect::<Vec<_>>().join(" "),
        heldout.iter().map(|d| d.display().to_string()).collect::<Vec<_>>().join(" "),
    )
    .unwrap();
    writeln!(md, "## Must show\n").unwrap();
    for c in &checks {
        writeln!(md, "- {c}").unwrap();
    }
    writeln!(md, "\n## Training runs\n").unwrap();
    for r in &runs {
        writeln!(md, "- {}: {}", r.label, r.summary).unwrap();
    }
    md.push_str(&body);
    writeln!(
        md,
        "\nBaselines tuned on the validation split of the training families, separately for each lookahead m: \
         constant-velocity window k ∈ {{2,3,4,6,8,12,16}}, Kalman (constant acceleration) process noise \
         q ∈ {{1e-10..1e-4}} × measurement noise r ∈ {{1e-8..1e-2}} (decades). The \"best simple baseline\" \
         takes at each m whichever of the three has the lowest *test* MSE (stricter than choosing on validation). \
         Chosen per m:\n"
    )
    .unwrap();
    header(&mut md, "baseline");
    for t in &tuned[1..] {
        write!(md, "| {} |", t.name).unwrap();
        t.choice.iter().for_each(|c| write!(md, " {c} |").unwrap());
        writeln!(md).unwrap();
    }
    let cnn = AttentionCnn::from_file(models.join("attention_cnn.safetensors")).expect("attention-CNN");
    writeln!(
        md,
        "\nShipped attention-CNN: `{}`, normalisation `{}` (cv_window {}) (see `models/README.md`).",
        cnn.meta().raw["config"],
        cnn.meta().normalisation,
        cnn.meta().cv_window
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
        for m in SHOW_MS {
            write!(c, ",{pname}@{m}").unwrap();
        }
    }
    c.push('\n');
    for i in 0..s.theta.len() {
        write!(c, "{:.2},{:.6}", i as f64 * 0.01, s.theta[i][s.axis]).unwrap();
        for (_, traj) in &trajs {
            for m in SHOW_MS {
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
