//! `teleopd eval`: the operator's view. Does the object in the robot hand
//! do what the object in the operator's hand does, and when?
//!
//! Each run is one single-axis task of the synthetic operator, through the
//! whole pipeline on the simulated clock ([`crate::lockstep`]): glove →
//! estimator → calibration → predictor → link → controller → the Rust hand
//! plant. The operator's true rotation (`GloveSample::truth_rotation`,
//! mirrored into the hand's frame) is read only here, to score; it never
//! feeds the pipeline.
//!
//! Per run, on the task's axis `a`, with `o(t)` the robot object's rotation
//! (hand states as the slave publishes them, before the link) and `u(t)`
//! the operator's:
//! - **gain k and lag L**: the least-squares fit `o(t) = k·u(t − L) + c`,
//!   `u` linearly interpolated between glove samples, for every L from
//!   −100 to 500 ms in 1 ms steps; the L with the smallest residual wins;
//! - **RMS at zero lag**: `sqrt(mean((o − u)²))` over the run, as a share of
//!   the motion's range `max u − min u`;
//! - **p99**: the 99th percentile of the angle between the two rotations
//!   (all three axes, rad);
//! - **leak**: RMS of the object's rotation about the two other axes, as a
//!   share of the range;
//! - **dropped**: the object's pose was lost or it moved more than 15 mm.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result, anyhow};
use nalgebra::Vector3;
use telehand_glove::{Axis, DatasetSpec, MotionModel, ObjectSpec, Operator, OperatorProfile, Shape, Split, TaskSpec};
use telehand_intent::Binding;
use telehand_kinematics::spatial::{exp_so3, log_so3};

use crate::config::Config;
use crate::lockstep::{self, Event};
use crate::pipeline::GloveInput;

/// One of the paper's twelve objects, as `python/telehand/sim/objects.py`
/// holds them: shape and characteristic size (edge of a cube, diameter of
/// a cylinder or sphere).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvalObject {
    /// O1 … O12.
    pub key: &'static str,
    /// What it is.
    pub name: &'static str,
    /// cube, cylinder or sphere.
    pub shape: &'static str,
    /// Size (m).
    pub size_m: f64,
}

/// O1-O12 (shapes and sizes of `python/telehand/sim/objects.py`; the Rust
/// plant's cylinder is as long as it is wide).
pub const OBJECTS: [EvalObject; 12] = [
    EvalObject { key: "O1", name: "hollow metal cube", shape: "cube", size_m: 0.050 },
    EvalObject { key: "O2", name: "hollow metal cylinder", shape: "cylinder", size_m: 0.050 },
    EvalObject { key: "O3", name: "hollow metal sphere", shape: "sphere", size_m: 0.054 },
    EvalObject { key: "O4", name: "solid plastic cube", shape: "cube", size_m: 0.045 },
    EvalObject { key: "O5", name: "hollow plastic cylinder", shape: "cylinder", size_m: 0.050 },
    EvalObject { key: "O6", name: "solid plastic sphere", shape: "sphere", size_m: 0.050 },
    EvalObject { key: "O7", name: "solid wooden cube", shape: "cube", size_m: 0.050 },
    EvalObject { key: "O8", name: "solid wooden cylinder", shape: "cylinder", size_m: 0.044 },
    EvalObject { key: "O9", name: "solid wooden sphere", shape: "sphere", size_m: 0.060 },
    EvalObject { key: "O10", name: "hollow cardboard cube", shape: "cube", size_m: 0.060 },
    EvalObject { key: "O11", name: "rubber ball", shape: "sphere", size_m: 0.050 },
    EvalObject { key: "O12", name: "plastic bottle", shape: "cylinder", size_m: 0.060 },
];

impl EvalObject {
    /// The operator's object of the same shape and size.
    pub fn spec(&self) -> ObjectSpec {
        let shape = match self.shape {
            "cylinder" => Shape::Cylinder,
            "sphere" => Shape::Sphere,
            _ => Shape::Cube,
        };
        ObjectSpec::new(shape, self.size_m)
    }
}

/// The operators of the evaluation: every named profile (calibration runs
/// use `steady` only), and the dataset's two test-split operators, which no
/// model was trained on.
pub fn operators() -> Vec<OperatorProfile> {
    let spec = DatasetSpec::default();
    let roster = spec.roster();
    let mut v = OperatorProfile::named();
    v.extend(
        roster
            .iter()
            .enumerate()
            .filter(|(i, _)| Split::of_operator(*i, spec.operators) == Split::Test)
            .map(|(_, p)| p.clone()),
    );
    v
}

/// An operator by name: a named profile (`fast`), or a personalised one
/// (`fast#77`; [`OperatorProfile::resolve`]).
pub fn operator_by_name(name: &str) -> Result<OperatorProfile> {
    OperatorProfile::resolve(name).map_err(|e| anyhow!(e))
}

/// The seed of one run: from the operator's and the object's places in the
/// full grid ([`operators`], [`OBJECTS`]) and the axis, so a run keeps its
/// seed (and its figures) in any sub-grid (`--quick`, `--operators`).
/// Operators outside the roster take a slot from their name.
pub fn run_seed(operator: &str, object: &str, axis: Axis) -> u64 {
    let roster = operators();
    let i = roster.iter().position(|p| p.name == operator).map_or_else(
        || {
            // FNV-1a of the name, past the roster's slots.
            let h = operator
                .bytes()
                .fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3));
            roster.len() as u64 + h % 10_000
        },
        |i| i as u64,
    );
    let j = OBJECTS.iter().position(|o| o.key == object).unwrap_or(OBJECTS.len()) as u64;
    1000 + 97 * i + 13 * j + axis.index() as u64
}

/// One run of the grid.
#[derive(Clone, Debug)]
pub struct RunSpec {
    /// The operator.
    pub operator: OperatorProfile,
    /// The object (operator's and robot's).
    pub object: EvalObject,
    /// The task's axis.
    pub axis: Axis,
    /// Link profile, both ways.
    pub link: String,
    /// Predictor kind.
    pub predictor: String,
    /// `master.estimator` and whether `master.calibration` is applied.
    pub variant: Variant,
    /// Task length (s).
    pub duration_s: f64,
    /// Seed of the operator and the link.
    pub seed: u64,
    /// The operator's motion family (`teleopd eval --motion`): the
    /// profiles' own move-and-wait unless asked; sines and via-points try
    /// the pipeline on motion of another shape.
    pub motion: MotionModel,
}

/// Estimator variant of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// The configured estimator and calibration (the product).
    Calibrated,
    /// The paper's estimator, uncalibrated.
    Paper,
}

impl Variant {
    /// Name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Calibrated => "calibrated",
            Variant::Paper => "paper",
        }
    }
}

/// The scores of one run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// What ran.
    pub spec: RunSpec,
    /// Gain k of the fit.
    pub gain: f64,
    /// Lag L of the fit (ms).
    pub lag_ms: f64,
    /// RMS error at zero lag / range.
    pub rms_share: f64,
    /// RMS of the object against the estimated intent θ (at its glove
    /// sample's time), at zero lag / range: the error that the link and the
    /// robot's response add to what the master knows. The estimator's own
    /// error, θ − u, is the same whatever the predictor.
    pub rms_vs_intent_share: f64,
    /// 99th percentile of the rotation error (rad).
    pub p99_rad: f64,
    /// Off-axis rotation RMS / range.
    pub leak_share: f64,
    /// Range of the operator's rotation (rad).
    pub range_rad: f64,
    /// The object was lost or moved away.
    pub dropped: bool,
    /// Lookahead the master chose at the end (samples).
    pub lookahead: usize,
    /// The estimator alone: gain of the estimated intent θ against the
    /// operator's rotation (same fit, at the glove sample's time).
    pub intent_gain: f64,
    /// The estimator alone: off-axis RMS of θ / range.
    pub intent_leak: f64,
    /// The estimator alone: lag of θ behind the operator (ms).
    pub intent_lag_ms: f64,
    /// The time series (s; operator and object rotation, hand frame), kept
    /// for plots.
    pub trace: Trace,
}

/// Time series of one run.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    /// Glove sample times (s).
    pub t_truth: Vec<f64>,
    /// The operator's rotation, mirrored into the hand frame.
    pub truth: Vec<Vector3<f64>>,
    /// Hand state times (s).
    pub t_object: Vec<f64>,
    /// The robot's object rotation since the grasp.
    pub object: Vec<Vector3<f64>>,
    /// Intent arrival times at the slave (s).
    pub t_intent: Vec<f64>,
    /// The estimated intent θ those intents carried (at their glove
    /// sample's time, `t_intent_sample`).
    pub intent: Vec<Vector3<f64>>,
    /// Their glove samples' times (s).
    pub t_intent_sample: Vec<f64>,
}

impl Trace {
    /// The intents in the order of their glove samples, each sample once: a
    /// link may reorder or duplicate them, and the fits interpolate in time.
    pub fn intents_in_sample_order(&mut self) {
        let t = &self.t_intent_sample;
        let mut order: Vec<usize> = (0..t.len()).collect();
        order.sort_by(|&i, &j| t[i].total_cmp(&t[j]));
        order.dedup_by(|i, j| t[*i] == t[*j]);
        self.t_intent = order.iter().map(|&i| self.t_intent[i]).collect();
        self.intent = order.iter().map(|&i| self.intent[i]).collect();
        self.t_intent_sample = order.iter().map(|&i| self.t_intent_sample[i]).collect();
    }
}

/// `u(t)` by linear interpolation (clamped at the ends).
fn interpolate(t: &[f64], u: &[f64], at: f64) -> f64 {
    let i = t.partition_point(|&x| x <= at);
    if i == 0 {
        return u[0];
    }
    if i >= t.len() {
        return u[t.len() - 1];
    }
    let (t0, t1) = (t[i - 1], t[i]);
    let s = (at - t0) / (t1 - t0);
    u[i - 1] + s * (u[i] - u[i - 1])
}

/// The fit `o(t) = k·u(t − L) + c` over lags from −100 to 500 ms (1 ms
/// steps): returns (k, L in ms, c). Samples of `o` earlier than the first
/// `u` sample plus L are left out.
pub fn fit_gain_lag(t_u: &[f64], u: &[f64], t_o: &[f64], o: &[f64]) -> (f64, f64, f64) {
    let mut best = (f64::INFINITY, 0.0, 0.0, 0.0);
    if t_u.len() < 2 || t_o.len() < 2 {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    for lag_ms in -100..=500 {
        let lag = lag_ms as f64 * 1e-3;
        let (mut n, mut sx, mut sy, mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for (&t, &y) in t_o.iter().zip(o) {
            let at = t - lag;
            if at < t_u[0] || at > t_u[t_u.len() - 1] {
                continue;
            }
            let x = interpolate(t_u, u, at);
            n += 1.0;
            sx += x;
            sy += y;
            sxx += x * x;
            sxy += x * y;
            syy += y * y;
        }
        if n < 10.0 {
            continue;
        }
        let vx = sxx - sx * sx / n;
        if vx <= 1e-12 {
            continue;
        }
        let k = (sxy - sx * sy / n) / vx;
        let c = (sy - k * sx) / n;
        let sse = syy - 2.0 * k * sxy - 2.0 * c * sy + k * k * sxx + 2.0 * k * c * sx + n * c * c;
        let mse = sse / n;
        if mse < best.0 {
            best = (mse, k, lag_ms as f64, c);
        }
    }
    (best.1, best.2, best.3)
}

/// `sqrt(mean((o − r)²))` over the samples of `o`, with `r` linearly
/// interpolated at their times (clamped at the ends); NaN without a
/// reference.
pub fn rms_at_zero_lag(t_r: &[f64], r: &[f64], t_o: &[f64], o: &[f64]) -> f64 {
    if r.is_empty() || o.is_empty() {
        return f64::NAN;
    }
    let se: f64 = t_o.iter().zip(o).map(|(&t, &y)| (y - interpolate(t_r, r, t)).powi(2)).sum();
    (se / o.len() as f64).sqrt()
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let i = ((p / 100.0) * (v.len() - 1) as f64).round() as usize;
    v[i.min(v.len() - 1)]
}

/// The configuration of one run: `base` with the run's task, object, link
/// and predictor (and, for [`Variant::Paper`], the paper's estimator
/// without calibration).
pub fn run_config(base: &Config, spec: &RunSpec) -> Result<Config> {
    let mut c = base.clone();
    c.master.tasks = vec![crate::config::TaskConfig {
        axis: spec.axis,
        shape: spec.object.spec().shape,
        size_m: spec.object.size_m,
        duration_s: spec.duration_s,
    }];
    c.slave.shape = spec.object.spec().shape;
    c.slave.size_m = spec.object.size_m;
    c.link.to_robot = spec.link.clone();
    c.link.to_operator = spec.link.clone();
    c.master.predictor = spec.predictor.parse()?;
    match spec.predictor.as_str() {
        "attention-cnn" => c.master.model = "models/attention_cnn.safetensors".into(),
        "lstm" => c.master.model = "models/lstm.safetensors".into(),
        _ => {}
    }
    c.run.seed = spec.seed;
    if spec.variant == Variant::Paper {
        c.master.estimator = telehand_intent::ContactModel::Paper;
        c.master.calibration = String::new();
        c.master.jitter_cutoff_hz = 0.0;
    }
    Ok(c)
}

/// Runs one task through the pipeline and scores it.
pub fn run_one(base: &Config, spec: &RunSpec) -> Result<RunResult> {
    let config = run_config(base, spec)?;
    let t0: u64 = 1_000_000_000;
    let task = TaskSpec::new(spec.axis).with_duration(spec.duration_s).with_rate(config.master.glove_rate_hz);
    let task = TaskSpec { start_ns: t0, ..task };
    let operator = Operator::with_motion(spec.operator.clone(), spec.object.spec(), task, spec.seed, spec.motion)
        .with_context(|| format!("operator {}", spec.operator.name))?;
    let binding = Binding::dexmo_to_allegro();
    let mut trace = Trace::default();
    let mut first_position: Option<Vector3<f64>> = None;
    let mut moved = 0.0f64;
    let outcome =
        lockstep::run_observed(&config, GloveInput::Recorded(Box::new(operator)), f64::INFINITY, None, |e| match e {
            Event::Glove(g) if g.has_truth == 1 => {
                trace.t_truth.push((g.header.stamp_ns - t0) as f64 * 1e-9);
                trace.truth.push(binding.mirror_rotation(&Vector3::from(g.truth_rotation)));
            }
            Event::IntentArrived(i, at) => {
                trace.t_intent.push(at.saturating_sub(t0) as f64 * 1e-9);
                trace.t_intent_sample.push((i.header.stamp_ns.saturating_sub(t0)) as f64 * 1e-9);
                trace.intent.push(Vector3::from(i.theta));
            }
            Event::HandState(s) => {
                trace.t_object.push((s.header.stamp_ns.saturating_sub(t0)) as f64 * 1e-9);
                trace.object.push(Vector3::from(s.object_rotation));
                let p = Vector3::from(s.object.position);
                let p0 = *first_position.get_or_insert(p);
                moved = moved.max((p - p0).norm());
            }
            _ => {}
        });
    let (summary_lookahead, lost) = match outcome {
        Ok(summary) => (summary.lookahead, false),
        // The Rust plant loses the object's pose when its contacts fail.
        Err(e) if format!("{e:#}").contains("object pose lost") => (0, true),
        Err(e) => return Err(e),
    };
    trace.intents_in_sample_order();
    let a = spec.axis.index();
    let u: Vec<f64> = trace.truth.iter().map(|v| v[a]).collect();
    let o: Vec<f64> = trace.object.iter().map(|v| v[a]).collect();
    let (gain, lag_ms, _) = fit_gain_lag(&trace.t_truth, &u, &trace.t_object, &o);
    let range = u.iter().cloned().fold(f64::MIN, f64::max) - u.iter().cloned().fold(f64::MAX, f64::min);
    let mut se = 0.0;
    let mut leak = 0.0;
    let mut angles = Vec::with_capacity(o.len());
    for (&t, v) in trace.t_object.iter().zip(&trace.object) {
        // The operator's rotation is about the task's axis only.
        let mut w = Vector3::zeros();
        w[a] = interpolate(&trace.t_truth, &u, t);
        se += (v[a] - w[a]).powi(2);
        leak += (0..3).filter(|&b| b != a).map(|b| v[b] * v[b]).sum::<f64>();
        angles.push(log_so3(&(exp_so3(&w).transpose() * exp_so3(v))).norm());
    }
    let n = o.len().max(1) as f64;
    let iu: Vec<f64> = trace.intent.iter().map(|v| v[a]).collect();
    let rms_vs_intent_share = rms_at_zero_lag(&trace.t_intent_sample, &iu, &trace.t_object, &o) / range;
    let (intent_gain, intent_lag_ms, _) = fit_gain_lag(&trace.t_truth, &u, &trace.t_intent_sample, &iu);
    let intent_leak =
        (trace.intent.iter().map(|v| (0..3).filter(|&b| b != a).map(|b| v[b] * v[b]).sum::<f64>()).sum::<f64>()
            / trace.intent.len().max(1) as f64)
            .sqrt()
            / range;
    Ok(RunResult {
        intent_lag_ms,
        intent_gain,
        intent_leak,
        spec: spec.clone(),
        gain,
        lag_ms,
        rms_share: (se / n).sqrt() / range,
        rms_vs_intent_share,
        p99_rad: percentile(&mut angles, 99.0),
        leak_share: (leak / n).sqrt() / range,
        range_rad: range,
        dropped: lost || moved > 0.015,
        lookahead: summary_lookahead,
        trace,
    })
}

/// Runs every spec on `threads` threads; results in the specs' order.
pub fn run_grid(base: &Config, specs: &[RunSpec], threads: usize, progress: bool) -> Result<Vec<RunResult>> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<RunResult>>>> = Mutex::new((0..specs.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    if i >= specs.len() {
                        break;
                    }
                    let r = run_one(base, &specs[i]);
                    if progress && (i + 1).is_multiple_of(100) {
                        eprintln!("eval: {} of {} runs", i + 1, specs.len());
                    }
                    results.lock().expect("no thread panics holding it")[i] = Some(r);
                }
            });
        }
    });
    results
        .into_inner()
        .expect("no thread panics holding it")
        .into_iter()
        .zip(specs)
        .map(|(r, s)| {
            r.expect("every run ran").with_context(|| {
                format!(
                    "run {} / {} / {} / {} / {} / {}",
                    s.operator.name,
                    s.object.key,
                    s.axis.name(),
                    s.link,
                    s.predictor,
                    s.motion.name()
                )
            })
        })
        .collect()
}

/// The grid: every operator × object × axis for each (link, predictor),
/// with the configured (calibrated) estimator; and the paper's estimator,
/// uncalibrated, on `paper_links` with the default predictor.
pub fn grid(
    operators: &[OperatorProfile],
    objects: &[EvalObject],
    links: &[&str],
    predictors: &[&str],
    default_predictor: &str,
    paper_links: &[&str],
    duration_s: f64,
) -> Vec<RunSpec> {
    let mut v = Vec::new();
    let mut push = |variant: Variant, link: &str, predictor: &str| {
        for op in operators {
            for obj in objects {
                for axis in Axis::ALL {
                    v.push(RunSpec {
                        operator: op.clone(),
                        object: *obj,
                        axis,
                        link: link.to_string(),
                        predictor: predictor.to_string(),
                        variant,
                        duration_s,
                        seed: run_seed(&op.name, obj.key, axis),
                        motion: MotionModel::MoveAndWait,
                    });
                }
            }
        }
    };
    for link in links {
        for p in predictors {
            push(Variant::Calibrated, link, p);
        }
    }
    for link in paper_links {
        push(Variant::Paper, link, default_predictor);
    }
    v
}

/// Median, min and max of the finite values of `v` (a run with no intent
/// has no error against θ; NaN where none is finite).
fn stats(v: &mut [f64]) -> (f64, f64, f64) {
    let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    let v = &mut v[..];
    let med = percentile(v, 50.0);
    let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    (med, lo, hi)
}

/// The share of the error the link adds that a predictor cancels, over
/// the calibrated runs of `link` with `predictor` (of `operator` only if
/// given): each run is paired with the same operator's, object's and axis's
/// runs on the ideal link with hold (the robot with no delay and no
/// prediction) and on `link` with hold; over the pairs none of which
/// dropped, `1 − Σ(e_P − e_0) / Σ(e_hold − e_0)`, with e the mean square
/// of the error at zero lag (the RMS share squared: independent errors add
/// as mean squares). Against the operator's truth (RMS) and against the
/// estimated intent (RMS vs θ). Above 1: the prediction also cancels some
/// of the robot's own lag, which the ideal link with hold keeps. `None`
/// without pairs or where the link added no error.
pub fn link_error_cancelled(
    results: &[RunResult],
    link: &str,
    predictor: &str,
    operator: Option<&str>,
) -> Option<(usize, f64, f64)> {
    let find = |of: &RunResult, link: &str, predictor: &str| {
        results.iter().find(|r| {
            r.spec.variant == Variant::Calibrated
                && r.spec.link == link
                && r.spec.predictor == predictor
                && r.spec.operator.name == of.spec.operator.name
                && r.spec.object.key == of.spec.object.key
                && r.spec.axis == of.spec.axis
        })
    };
    let (mut n, mut added, mut left, mut added_theta, mut left_theta) = (0, 0.0, 0.0, 0.0, 0.0);
    for p in results.iter().filter(|r| {
        r.spec.variant == Variant::Calibrated
            && r.spec.link == link
            && r.spec.predictor == predictor
            && operator.is_none_or(|o| r.spec.operator.name == o)
    }) {
        let (Some(ideal), Some(hold)) = (find(p, "ideal", "hold"), find(p, link, "hold")) else { continue };
        let runs = [ideal, hold, p];
        let finite = runs.iter().all(|r| r.rms_share.is_finite() && r.rms_vs_intent_share.is_finite());
        if !finite || runs.iter().any(|r| r.dropped) {
            continue;
        }
        let ms = |r: &RunResult| r.rms_share.powi(2);
        let ms_theta = |r: &RunResult| r.rms_vs_intent_share.powi(2);
        n += 1;
        added += ms(hold) - ms(ideal);
        left += ms(p) - ms(ideal);
        added_theta += ms_theta(hold) - ms_theta(ideal);
        left_theta += ms_theta(p) - ms_theta(ideal);
    }
    (n > 0 && added > 0.0 && added_theta > 0.0).then(|| (n, 1.0 - left / added, 1.0 - left_theta / added_theta))
}

/// Every run as CSV (one header line).
pub fn csv(results: &[RunResult]) -> String {
    let mut s = String::from(
        "variant,link,predictor,operator,object,shape,size_m,axis,gain,lag_ms,rms_share,p99_rad,leak_share,range_rad,dropped,lookahead,intent_gain,intent_leak,intent_lag_ms,rms_vs_intent_share,motion\n",
    );
    for r in results {
        let p = &r.spec;
        s.push_str(&format!(
            "{},{},{},{},{},{},{:.3},{},{:.4},{:.0},{:.4},{:.4},{:.4},{:.4},{},{},{:.4},{:.4},{:.0},{:.4},{}\n",
            p.variant.name(),
            p.link,
            p.predictor,
            p.operator.name,
            p.object.key,
            p.object.shape,
            p.object.size_m,
            p.axis.name(),
            r.gain,
            r.lag_ms,
            r.rms_share,
            r.p99_rad,
            r.leak_share,
            r.range_rad,
            r.dropped,
            r.lookahead,
            r.intent_gain,
            r.intent_leak,
            r.intent_lag_ms,
            r.rms_vs_intent_share,
            p.motion.name()
        ));
    }
    s
}

/// The traces of the given runs as CSV (run index, t, axis value of the
/// operator, of the object), for plots.
pub fn traces_csv(results: &[RunResult], pick: &[usize]) -> String {
    let mut s = String::from("run,label,series,t,value\n");
    for &i in pick {
        let r = &results[i];
        let a = r.spec.axis.index();
        let label = format!(
            "{} {} {} about {} ({}; {})",
            r.spec.variant.name(),
            r.spec.operator.name,
            r.spec.object.key,
            r.spec.axis.name(),
            r.spec.link,
            r.spec.predictor
        );
        for (t, v) in r.trace.t_truth.iter().zip(&r.trace.truth) {
            s.push_str(&format!("{i},{label},operator,{t:.3},{:.5}\n", v[a]));
        }
        for (t, v) in r.trace.t_object.iter().zip(&r.trace.object) {
            s.push_str(&format!("{i},{label},robot,{t:.3},{:.5}\n", v[a]));
        }
    }
    s
}

/// What a group of runs must show (docs/fidelity.md's criteria).
fn passes(r: &RunResult) -> (bool, bool) {
    let gain_ok = (0.9..=1.1).contains(&r.gain) && r.leak_share < 0.10 && !r.dropped;
    let lag_ok = r.lag_ms <= 15.0 && r.rms_share <= 0.10 && !r.dropped;
    (gain_ok, lag_ok)
}

/// The markdown page.
pub fn markdown(results: &[RunResult], command: &str, calibration: &str, default_predictor: &str) -> String {
    let mut md = String::new();
    md.push_str("# The operator's view: fidelity (generated)\n\n");
    md.push_str(&format!("Generated by `{command}`. Calibration: {calibration}.\n\n"));
    md.push_str(
        "Each run is one single-axis task of a synthetic operator, through the whole pipeline on the \
         simulated clock (`teleopd::lockstep`: glove → estimator → calibration → predictor → link → \
         resolved-rate and impedance controller → the Rust hand plant). The operator's true rotation \
         (`GloveSample::truth_rotation`, mirrored into the right hand's frame: x and z change sign) is \
         read only to score; it never feeds the pipeline.\n\n\
         Per run, on the task's axis, with o(t) the robot object's rotation since the grasp (hand states \
         as the slave publishes them, before the link back) and u(t) the operator's:\n\n\
         - **gain k, lag L**: least squares `o(t) = k·u(t − L) + c` (u linearly interpolated between glove \
         samples) for every L from −100 to 500 ms in 1 ms steps; the L with the smallest mean squared \
         residual and its k;\n\
         - **RMS**: `sqrt(mean((o − u)²))` at zero lag, as a share of the motion's range `max u − min u`;\n\
         - **RMS vs θ**: the same against the estimated intent θ(t) the intents carried (at their glove \
         sample's time) instead of u: the error that the link and the robot's response add to what the \
         master knows, which a predictor acts on (the estimator's own error, θ − u, is the same for every \
         predictor);\n\
         - **p99**: 99th percentile of the angle between the two rotations (all axes, rad);\n\
         - **leak**: RMS of the object's rotation about the two other axes, as a share of the range;\n\
         - **dropped**: the object's pose was lost or it moved more than 15 mm.\n\n\
         Criteria: *gain* = k in [0.9, 1.1] and leak < 10 % (issue 14); *lag* = L ≤ 15 ms and RMS ≤ 10 % \
         (issue 15, 5g link); neither holds for a dropped object. Every run is in `docs/fidelity.csv`.\n\n",
    );
    // Groups by (variant, link, predictor).
    let mut keys: Vec<(Variant, String, String)> = Vec::new();
    for r in results {
        let k = (r.spec.variant, r.spec.link.clone(), r.spec.predictor.clone());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    md.push_str("## Every group\n\n");
    md.push_str(
        "| estimator | link | predictor | runs | gain median [min, max] | lag ms median [min, max] | RMS median / max | RMS vs θ median / max | p99 rad median | leak max | dropped | gain ok | lag ok |\n",
    );
    md.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (variant, link, pred) in &keys {
        let g: Vec<&RunResult> = results
            .iter()
            .filter(|r| r.spec.variant == *variant && &r.spec.link == link && &r.spec.predictor == pred)
            .collect();
        let (gm, gl, gh) = stats(&mut g.iter().map(|r| r.gain).collect::<Vec<_>>());
        let (lm, ll, lh) = stats(&mut g.iter().map(|r| r.lag_ms).collect::<Vec<_>>());
        let (rm, _, rh) = stats(&mut g.iter().map(|r| r.rms_share).collect::<Vec<_>>());
        let (dm, _, dh) = stats(&mut g.iter().map(|r| r.rms_vs_intent_share).collect::<Vec<_>>());
        let (pm, _, _) = stats(&mut g.iter().map(|r| r.p99_rad).collect::<Vec<_>>());
        let (_, _, kh) = stats(&mut g.iter().map(|r| r.leak_share).collect::<Vec<_>>());
        let dropped = g.iter().filter(|r| r.dropped).count();
        let gain_ok = g.iter().filter(|r| passes(r).0).count();
        let lag_ok = g.iter().filter(|r| passes(r).1).count();
        md.push_str(&format!(
            "| {} | {link} | {pred} | {} | {gm:.2} [{gl:.2}, {gh:.2}] | {lm:.0} [{ll:.0}, {lh:.0}] | {:.1} % / {:.1} % | {:.1} % / {:.1} % | {pm:.3} | {:.1} % | {dropped} | {gain_ok} | {lag_ok} |\n",
            variant.name(),
            g.len(),
            100.0 * rm,
            100.0 * rh,
            100.0 * dm,
            100.0 * dh,
            100.0 * kh
        ));
    }
    // What each predictor cancels of the error the 5g link adds.
    let predictors: Vec<&String> = keys
        .iter()
        .filter(|(v, l, p)| *v == Variant::Calibrated && l == "5g" && p != "hold")
        .map(|(_, _, p)| p)
        .collect();
    if !predictors.is_empty() && link_error_cancelled(results, "5g", predictors[0], None).is_some() {
        md.push_str(
            "\n## What prediction cancels of the error the link adds\n\n\
             Each 5g run is paired with the same operator's, object's and axis's runs on the ideal link with \
             hold (no delay, no prediction) and on 5g with hold; the share is `1 − Σ(e − e_ideal) / \
             Σ(e_hold − e_ideal)` over the pairs that kept their object, e the mean square error at zero \
             lag (the RMS squared, in which independent errors add). Against the operator's truth and \
             against the estimated intent θ (which leaves the estimator's own error out). Above 100 %: the \
             prediction also cancels some of the robot's own response lag, which the ideal link with hold \
             keeps.\n\n| predictor | operator | pairs | share cancelled (vs the operator) | share cancelled (vs θ) |\n|---|---|---|---|---|\n",
        );
        for pred in &predictors {
            let mut rows: Vec<Option<String>> = vec![None];
            if *pred == default_predictor {
                let mut names: Vec<String> = Vec::new();
                for r in results.iter().filter(|r| r.spec.variant == Variant::Calibrated) {
                    if !names.contains(&r.spec.operator.name) {
                        names.push(r.spec.operator.name.clone());
                    }
                }
                rows.extend(names.into_iter().map(Some));
            }
            for who in rows {
                if let Some((n, share, share_theta)) = link_error_cancelled(results, "5g", pred, who.as_deref()) {
                    md.push_str(&format!(
                        "| {pred} | {} | {n} | {:.0} % | {:.0} % |\n",
                        who.as_deref().unwrap_or("every operator"),
                        100.0 * share,
                        100.0 * share_theta
                    ));
                }
            }
        }
    }
    // Per axis and object on the 5g link, default predictor, both estimators.
    for variant in [Variant::Calibrated, Variant::Paper] {
        let g: Vec<&RunResult> = results
            .iter()
            .filter(|r| r.spec.variant == variant && r.spec.link == "5g" && r.spec.predictor == default_predictor)
            .collect();
        if g.is_empty() {
            continue;
        }
        md.push_str(&format!(
            "\n## 5g, {default_predictor}, {} estimator: per object and axis (over every operator)\n\n",
            variant.name()
        ));
        md.push_str("| object | axis | gain [min, max] | lag ms [min, max] | RMS max | leak max | dropped |\n|---|---|---|---|---|---|---|\n");
        for obj in OBJECTS {
            for axis in Axis::ALL {
                let h: Vec<&&RunResult> =
                    g.iter().filter(|r| r.spec.object.key == obj.key && r.spec.axis == axis).collect();
                if h.is_empty() {
                    continue;
                }
                let (_, gl, gh) = stats(&mut h.iter().map(|r| r.gain).collect::<Vec<_>>());
                let (_, ll, lh) = stats(&mut h.iter().map(|r| r.lag_ms).collect::<Vec<_>>());
                let (_, _, rh) = stats(&mut h.iter().map(|r| r.rms_share).collect::<Vec<_>>());
                let (_, _, kh) = stats(&mut h.iter().map(|r| r.leak_share).collect::<Vec<_>>());
                md.push_str(&format!(
                    "| {} {} ({} {:.0} mm) | {} | [{gl:.2}, {gh:.2}] | [{ll:.0}, {lh:.0}] | {:.1} % | {:.1} % | {} |\n",
                    obj.key,
                    obj.name,
                    obj.shape,
                    obj.size_m * 1e3,
                    axis.name(),
                    100.0 * rh,
                    100.0 * kh,
                    h.iter().filter(|r| r.dropped).count()
                ));
            }
        }
        md.push_str("\nPer operator (every object and axis):\n\n| operator | gain [min, max] | lag ms [min, max] | RMS max | leak max |\n|---|---|---|---|---|\n");
        let mut names: Vec<String> = Vec::new();
        for r in &g {
            if !names.contains(&r.spec.operator.name) {
                names.push(r.spec.operator.name.clone());
            }
        }
        for name in names {
            let h: Vec<&&RunResult> = g.iter().filter(|r| r.spec.operator.name == name).collect();
            let (_, gl, gh) = stats(&mut h.iter().map(|r| r.gain).collect::<Vec<_>>());
            let (_, ll, lh) = stats(&mut h.iter().map(|r| r.lag_ms).collect::<Vec<_>>());
            let (_, _, rh) = stats(&mut h.iter().map(|r| r.rms_share).collect::<Vec<_>>());
            let (_, _, kh) = stats(&mut h.iter().map(|r| r.leak_share).collect::<Vec<_>>());
            md.push_str(&format!(
                "| {name} | [{gl:.2}, {gh:.2}] | [{ll:.0}, {lh:.0}] | {:.1} % | {:.1} % |\n",
                100.0 * rh,
                100.0 * kh
            ));
        }
    }
    md
}

/// `teleopd eval`: runs the grid, writes `output` (markdown), `*.csv`
/// beside it (every run) and `*-traces.csv` (a few runs' time series, for
/// `python -m telehand.fidelity_plots`).
/// Restrictions of the grid (`teleopd eval --links … --predictors …
/// --operators …`).
#[derive(Clone, Debug, Default)]
pub struct Only {
    /// Link profiles to keep.
    pub links: Option<Vec<String>>,
    /// Predictors to keep.
    pub predictors: Option<Vec<String>>,
    /// Operator profiles to keep (by name).
    pub operators: Option<Vec<String>>,
    /// Objects to keep (keys, `O1`-`O12`).
    pub objects: Option<Vec<String>>,
    /// Axes to keep (`x`, `y`, `z`).
    pub axes: Option<Vec<String>>,
    /// The operators' motion family (move-and-wait by default; it does not
    /// narrow the grid).
    pub motion: MotionModel,
}

impl Only {
    fn restricts(&self) -> bool {
        self.links.is_some()
            || self.predictors.is_some()
            || self.operators.is_some()
            || self.objects.is_some()
            || self.axes.is_some()
    }
}

/// The objects of `among` named by `keys` (`--objects`), in that order.
fn objects_by_key(among: &[EvalObject], keys: &[String]) -> Result<Vec<EvalObject>> {
    keys.iter()
        .map(|k| {
            among.iter().find(|o| o.key == k.as_str()).copied().ok_or_else(|| {
                let known: Vec<&str> = among.iter().map(|o| o.key).collect();
                anyhow::anyhow!("--objects: unknown object {k:?} (the objects are {})", known.join(", "))
            })
        })
        .collect()
}

/// The motion family named `name` (`--motion`; move-and-wait when absent).
pub fn motion_by_name(name: Option<&str>) -> Result<MotionModel> {
    let Some(name) = name else { return Ok(MotionModel::MoveAndWait) };
    MotionModel::by_name(name).ok_or_else(|| {
        let known: Vec<&str> = MotionModel::ALL.iter().map(|m| m.name()).collect();
        anyhow!("--motion: unknown motion {name:?} (the families are {})", known.join(", "))
    })
}

/// The axes named `x`, `y` or `z` (`--axes`).
fn axes_by_name(names: &[String]) -> Result<Vec<Axis>> {
    names
        .iter()
        .map(|n| {
            Axis::ALL
                .into_iter()
                .find(|a| a.name() == n.as_str())
                .ok_or_else(|| anyhow::anyhow!("--axes: unknown axis {n:?} (x, y or z)"))
        })
        .collect()
}

pub fn main(
    config: &Config,
    output: &std::path::Path,
    quick: bool,
    threads: Option<usize>,
    task_s: f64,
    only: &Only,
) -> Result<()> {
    let all_ops = operators();
    let default_predictor = config.master.predictor.to_string();
    let (ops, objects, links, predictors): (Vec<OperatorProfile>, Vec<EvalObject>, Vec<&str>, Vec<&str>) = if quick {
        let ops = all_ops
            .iter()
            .filter(|p| ["steady", "fast"].contains(&p.name.as_str()) || p.name.contains('#'))
            .take(3)
            .cloned()
            .collect();
        let objects = OBJECTS.iter().filter(|o| ["O1", "O3", "O5", "O10"].contains(&o.key)).copied().collect();
        (ops, objects, vec!["5g"], vec!["hold", default_predictor.as_str()])
    } else {
        (
            all_ops.clone(),
            OBJECTS.to_vec(),
            vec!["ideal", "5g", "satellite"],
            vec!["hold", "constant-velocity", default_predictor.as_str()],
        )
    };
    let mut predictors = predictors;
    predictors.dedup();
    let ops: Vec<OperatorProfile> = match &only.operators {
        Some(names) => names.iter().map(|n| operator_by_name(n)).collect::<Result<_>>().context("--operators")?,
        None => ops,
    };
    let links: Vec<&str> = match &only.links {
        Some(l) => l.iter().map(String::as_str).collect(),
        None => links,
    };
    let predictors: Vec<&str> = match &only.predictors {
        Some(p) => p.iter().map(String::as_str).collect(),
        None => predictors,
    };
    let objects = match &only.objects {
        Some(keys) => objects_by_key(&objects, keys)?,
        None => objects,
    };
    let axes = match &only.axes {
        Some(names) => axes_by_name(names)?,
        None => Axis::ALL.to_vec(),
    };
    let paper: &[&str] = if only.restricts() { &[] } else { &["5g"] };
    let mut specs = grid(&ops, &objects, &links, &predictors, &default_predictor, paper, task_s);
    specs.retain(|s| axes.contains(&s.axis));
    let motion = only.motion;
    specs.iter_mut().for_each(|s| s.motion = motion);
    let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    eprintln!("eval: {} runs on {threads} threads", specs.len());
    let started = std::time::Instant::now();
    let results = run_grid(config, &specs, threads, true)?;
    eprintln!("eval: done in {:.0} s", started.elapsed().as_secs_f64());
    let calibration = match config.master.load_calibration()? {
        Some((_, c)) => format!(
            "`{}` (operator `{}`, {} holds, residual {:.4} rad; {})",
            config.master.calibration, c.operator, c.fit.holds, c.fit.residual_rms_rad, c.routine
        ),
        None => "none".into(),
    };
    let mut command = if quick { "teleopd eval --quick" } else { "scripts/eval_fidelity.sh" }.to_string();
    if motion != MotionModel::MoveAndWait {
        command.push_str(&format!(" --motion {}", motion.name()));
    }
    let mut md = markdown(&results, &command, &calibration, &default_predictor);
    // The hand-written reading of the figures, kept beside the page.
    let notes = output
        .with_file_name(format!("{}-notes.md", output.file_stem().and_then(|s| s.to_str()).unwrap_or("fidelity")));
    if let Ok(text) = std::fs::read_to_string(&notes) {
        md.push('\n');
        md.push_str(&text);
    }
    let csv_path = output.with_extension("csv");
    let traces_path = output
        .with_file_name(format!("{}-traces.csv", output.file_stem().and_then(|s| s.to_str()).unwrap_or("fidelity")));
    let find = |variant: Variant, op: &str, obj: &str, axis: Axis| {
        results.iter().position(|r| {
            r.spec.variant == variant
                && r.spec.operator.name == op
                && r.spec.object.key == obj
                && r.spec.axis == axis
                && r.spec.link == "5g"
                && r.spec.predictor == default_predictor
        })
    };
    let picks: Vec<usize> = [
        find(Variant::Calibrated, "steady", "O1", Axis::Z),
        find(Variant::Calibrated, "steady", "O5", Axis::X),
        find(Variant::Calibrated, "steady", "O3", Axis::Y),
        find(Variant::Paper, "steady", "O1", Axis::Z),
    ]
    .into_iter()
    .flatten()
    .collect();
    if let Some(dir) = output.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    }
    std::fs::write(output, &md).with_context(|| format!("{}: cannot write", output.display()))?;
    std::fs::write(&csv_path, csv(&results)).with_context(|| format!("{}: cannot write", csv_path.display()))?;
    std::fs::write(&traces_path, traces_csv(&results, &picks))
        .with_context(|| format!("{}: cannot write", traces_path.display()))?;
    print!("{md}");
    eprintln!("wrote {}, {}, {}", output.display(), csv_path.display(), traces_path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth move-and-hold signal (rad) and its samples at `rate` Hz.
    fn signal(rate: f64, from: f64, to: f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..((to - from) * rate) as usize).map(|i| from + i as f64 / rate).collect();
        let u = t.iter().map(|&t| 0.4 * (1.3 * t).sin() + 0.2 * (0.5 * t).cos().powi(3)).collect();
        (t, u)
    }

    #[test]
    fn the_fit_recovers_a_known_gain_lag_and_offset() {
        let (t_u, u) = signal(100.0, 0.0, 8.0);
        // The object: 0.85 · u(t − 37 ms) + 0.05, sampled at 333 Hz on its
        // own clock (the analytic signal, not an interpolation of u).
        let (t_o, _) = signal(333.0, 0.5, 7.5);
        let o: Vec<f64> = t_o
            .iter()
            .map(|&t| {
                let s = t - 0.037;
                0.85 * (0.4 * (1.3 * s).sin() + 0.2 * (0.5 * s).cos().powi(3)) + 0.05
            })
            .collect();
        let (k, lag_ms, c) = fit_gain_lag(&t_u, &u, &t_o, &o);
        assert!((k - 0.85).abs() < 1e-3, "gain {k}");
        assert_eq!(lag_ms, 37.0);
        assert!((c - 0.05).abs() < 1e-3, "offset {c}");
        // A lead (negative lag) is found too.
        let o_early: Vec<f64> = t_o
            .iter()
            .map(|&t| 1.1 * (0.4 * (1.3 * (t + 0.02)).sin() + 0.2 * (0.5 * (t + 0.02)).cos().powi(3)))
            .collect();
        let (k, lag_ms, _) = fit_gain_lag(&t_u, &u, &t_o, &o_early);
        assert!((k - 1.1).abs() < 1e-3, "gain {k}");
        assert_eq!(lag_ms, -20.0);
    }

    /// A ramp of slope v trailed by L has the analytic RMS v·L at zero lag;
    /// a sine of amplitude A trailed by a quarter period, A (the RMS of
    /// A·(sin + cos)); with no reference it is NaN.
    #[test]
    fn the_rms_at_zero_lag_is_the_analytic_one() {
        let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 1e-3).collect();
        let (v, lag) = (1.7, 0.045);
        let ramp: Vec<f64> = t.iter().map(|&t| v * t).collect();
        let t_o: Vec<f64> = (0..300).map(|i| 0.1 + i as f64 * 3e-3).collect();
        let trailing: Vec<f64> = t_o.iter().map(|&t| v * (t - lag)).collect();
        assert!((rms_at_zero_lag(&t, &ramp, &t_o, &trailing) - v * lag).abs() < 1e-9);
        let w = 2.0 * std::f64::consts::PI;
        let sine: Vec<f64> = t.iter().map(|&t| 0.3 * (w * t).sin()).collect();
        let t_o: Vec<f64> = (0..1000).map(|i| i as f64 * 1e-3).collect();
        let quarter: Vec<f64> = t_o.iter().map(|&t| 0.3 * (w * (t - 0.25)).sin()).collect();
        assert!((rms_at_zero_lag(&t, &sine, &t_o, &quarter) - 0.3).abs() < 1e-3);
        assert!(rms_at_zero_lag(&[], &[], &t_o, &quarter).is_nan());
    }

    /// Intents the link reordered and duplicated are scored in the order of
    /// their samples, each once; the group statistics skip a run's NaN.
    #[test]
    fn reordered_intents_are_sorted_and_nan_is_left_out_of_the_statistics() {
        let mut trace = Trace {
            t_intent: vec![0.0; 4],
            t_intent_sample: vec![0.02, 0.01, 0.02, 0.0],
            intent: [2.0, 1.0, 2.0, 0.0].iter().map(|&x| Vector3::new(x, 0.0, 0.0)).collect(),
            ..Trace::default()
        };
        trace.intents_in_sample_order();
        assert_eq!(trace.t_intent_sample, [0.0, 0.01, 0.02]);
        assert_eq!(trace.intent.iter().map(|v| v.x).collect::<Vec<_>>(), [0.0, 1.0, 2.0]);
        assert_eq!(trace.t_intent.len(), 3);
        assert_eq!(stats(&mut [3.0, f64::NAN, 1.0, 2.0]), (2.0, 1.0, 3.0));
        assert!(stats(&mut [f64::NAN]).0.is_nan());
    }

    #[test]
    fn the_fit_of_too_few_samples_is_nan_not_a_number_made_up() {
        let (k, lag, c) = fit_gain_lag(&[0.0], &[1.0], &[0.0, 1.0], &[1.0, 2.0]);
        assert!(k.is_nan() && lag.is_nan() && c.is_nan());
    }

    #[test]
    fn a_personalised_operator_by_name_is_the_datasets_own() {
        let spec = DatasetSpec::default();
        let roster = spec.roster();
        for want in roster.iter().filter(|p| ["hesitant#2034", "tremor#2035", "steady#2024"].contains(&p.name.as_str()))
        {
            let got = operator_by_name(&want.name).unwrap();
            assert_eq!(format!("{got:?}"), format!("{want:?}"));
        }
        // Any seed, and a named profile as it is.
        assert_eq!(operator_by_name("fast#77").unwrap().name, "fast#77");
        assert_ne!(
            format!("{:?}", operator_by_name("fast#77").unwrap()),
            format!("{:?}", operator_by_name("fast#78").unwrap())
        );
        assert_eq!(
            format!("{:?}", operator_by_name("slow").unwrap()),
            format!("{:?}", OperatorProfile::by_name("slow").unwrap())
        );
    }

    #[test]
    fn a_bad_operator_name_says_what_is_wrong() {
        let e = format!("{:#}", operator_by_name("nobody").unwrap_err());
        assert!(e.contains("\"nobody\"") && e.contains("unknown profile") && e.contains("large-amplitude"), "{e}");
        let e = format!("{:#}", operator_by_name("fast#soon").unwrap_err());
        assert!(e.contains("fast#soon") && e.contains("seed"), "{e}");
        let e = format!("{:#}", operator_by_name("quick#3").unwrap_err());
        assert!(e.contains("\"quick\""), "{e}");
    }

    #[test]
    fn objects_and_axes_are_picked_by_name_and_a_bad_one_says_what_is_wrong() {
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let picked = objects_by_key(&OBJECTS, &names(&["O10", "O2"])).unwrap();
        assert_eq!(picked.iter().map(|o| o.key).collect::<Vec<_>>(), ["O10", "O2"]);
        let e = format!("{:#}", objects_by_key(&OBJECTS, &names(&["O13"])).unwrap_err());
        assert!(e.contains("--objects") && e.contains("\"O13\"") && e.contains("O12"), "{e}");
        assert_eq!(axes_by_name(&names(&["z", "x"])).unwrap(), [Axis::Z, Axis::X]);
        let e = format!("{:#}", axes_by_name(&names(&["w"])).unwrap_err());
        assert!(e.contains("--axes") && e.contains("\"w\""), "{e}");
    }

    /// `--motion` names a family, and a bad name lists them.
    #[test]
    fn the_motion_is_picked_by_name_and_a_bad_one_says_what_is_wrong() {
        assert_eq!(motion_by_name(None).unwrap(), MotionModel::MoveAndWait);
        assert_eq!(motion_by_name(Some("via-points")).unwrap(), MotionModel::ViaPoints);
        let e = format!("{:#}", motion_by_name(Some("waves")).unwrap_err());
        assert!(e.contains("--motion") && e.contains("\"waves\"") && e.contains("sines"), "{e}");
    }

    /// A run follows its spec's motion family: move-and-wait holds still
    /// between moves (the steady profile), via-points dwell at one in ten
    /// via-points and pass the others with speed, so the operator's true
    /// rotation is still (under 0.05 rad/s over 50 ms) over far less of a
    /// via-points run; the pipeline scores either.
    #[test]
    fn a_run_follows_its_motion_family() {
        let config = Config::default();
        let op = operator_by_name("steady").unwrap();
        let object = *OBJECTS.iter().find(|o| o.key == "O1").unwrap();
        let still = |motion: MotionModel| {
            let spec = RunSpec {
                operator: op.clone(),
                object,
                axis: Axis::X,
                link: "ideal".into(),
                predictor: "hold".into(),
                variant: Variant::Calibrated,
                duration_s: 8.0,
                seed: 11,
                motion,
            };
            let r = run_one(&config, &spec).unwrap();
            assert!(!r.dropped && r.gain.is_finite(), "{motion:?}: {r:?}");
            let (t, a) = (&r.trace.t_truth, spec.axis.index());
            let n = t.len() - 1;
            // The truth carries tremor: its speed over 50 ms.
            let k = 5;
            (k..n)
                .filter(|&i| ((r.trace.truth[i][a] - r.trace.truth[i - k][a]) / (t[i] - t[i - k])).abs() < 0.05)
                .count() as f64
                / (n - k) as f64
        };
        let (waits, via) = (still(MotionModel::MoveAndWait), still(MotionModel::ViaPoints));
        assert!(waits > 0.2 && via < 0.5 * waits, "still {waits:.2} of move-and-wait, {via:.2} of via-points");
    }

    #[test]
    fn a_run_keeps_its_seed_in_any_sub_grid() {
        let all = operators();
        let full = grid(&all, &OBJECTS, &["5g"], &["hold"], "hold", &[], 8.0);
        let fast = OperatorProfile::by_name("fast").unwrap();
        let o5 = *OBJECTS.iter().find(|o| o.key == "O5").unwrap();
        let sub = grid(&[fast], &[o5], &["5g"], &["hold"], "hold", &[], 8.0);
        assert_eq!(sub.len(), 3);
        for s in &sub {
            let f =
                full.iter().find(|f| f.operator.name == "fast" && f.object.key == "O5" && f.axis == s.axis).unwrap();
            assert_eq!(f.seed, s.seed);
        }
        // Every run of the full grid has its own seed.
        let mut seeds: Vec<u64> = full.iter().map(|s| s.seed).collect();
        seeds.sort_unstable();
        seeds.dedup();
        assert_eq!(seeds.len(), full.len());
        // An operator outside the roster gets a slot of its own, the same
        // every time.
        let a = run_seed("fast#77", "O1", Axis::X);
        assert_eq!(a, run_seed("fast#77", "O1", Axis::X));
        assert!(full.iter().all(|s| s.seed != a));
    }

    /// Runs whose errors are set by hand: on the ideal link with hold 3 %,
    /// on 5g with hold 5 %, with the predictor 4 % (one operator) and 3 %
    /// (the other). The link adds 0.05² − 0.03² of mean square; the
    /// predictor leaves 0.04² − 0.03² of it (1 − 7/16 cancelled) and none.
    /// A dropped run leaves its pair out; without the ideal link's runs
    /// there is nothing to pair with.
    #[test]
    fn the_share_of_the_links_error_cancelled_is_the_analytic_one() {
        let ops = operators();
        let (a, b) = (&ops[0], &ops[1]);
        let objects = [OBJECTS[0]];
        let specs = grid(&[a.clone(), b.clone()], &objects, &["ideal", "5g"], &["hold", "cnn"], "cnn", &[], 1.0);
        let result = |spec: &RunSpec| {
            let rms = match (spec.link.as_str(), spec.predictor.as_str()) {
                ("ideal", _) => 0.03,
                ("5g", "hold") => 0.05,
                _ if spec.operator.name == a.name => 0.04,
                _ => 0.03,
            };
            RunResult {
                spec: spec.clone(),
                gain: 1.0,
                lag_ms: 0.0,
                rms_share: rms,
                rms_vs_intent_share: 0.5 * rms,
                p99_rad: 0.0,
                leak_share: 0.0,
                range_rad: 0.3,
                dropped: false,
                lookahead: 0,
                intent_gain: 1.0,
                intent_leak: 0.0,
                intent_lag_ms: 0.0,
                trace: Trace::default(),
            }
        };
        let mut results: Vec<RunResult> = specs.iter().map(result).collect();
        let share_a = 1.0 - (0.04f64.powi(2) - 0.03f64.powi(2)) / (0.05f64.powi(2) - 0.03f64.powi(2));
        let (n, share, share_theta) = link_error_cancelled(&results, "5g", "cnn", Some(&a.name)).unwrap();
        assert_eq!(n, 3);
        assert!((share - share_a).abs() < 1e-12 && (share_theta - share_a).abs() < 1e-12, "{share} {share_theta}");
        let (_, share, _) = link_error_cancelled(&results, "5g", "cnn", Some(&b.name)).unwrap();
        assert!((share - 1.0).abs() < 1e-12, "{share}");
        // Every operator: the sums, not the mean of the shares.
        let both = 1.0 - 3.0 * (0.04f64.powi(2) - 0.03f64.powi(2)) / (6.0 * (0.05f64.powi(2) - 0.03f64.powi(2)));
        let (n, share, _) = link_error_cancelled(&results, "5g", "cnn", None).unwrap();
        assert_eq!(n, 6);
        assert!((share - both).abs() < 1e-12, "{share} against {both}");
        let i = results.iter().position(|r| r.spec.operator.name == a.name && r.spec.link == "ideal").unwrap();
        results[i].dropped = true;
        assert_eq!(link_error_cancelled(&results, "5g", "cnn", Some(&a.name)).unwrap().0, 2);
        results.retain(|r| r.spec.link != "ideal");
        assert!(link_error_cancelled(&results, "5g", "cnn", None).is_none());
    }
}
