//! The master stage's logic: glove source → intent estimator (Algorithm 2)
//! → predictor, and the figures the operator side can measure.

use std::collections::VecDeque;

use anyhow::{Context, Result, bail};
use nalgebra::{Matrix3, Vector3};
use telehand_glove::{GloveSource, ObjectSpec, Operator, OperatorProfile, TaskSpec};
use telehand_intent::{IntentEstimator, quaternion_xyzw, rodrigues};
use telehand_kinematics::spatial::{exp_so3, log_so3};
use telehand_msgs::{GloveSample, HandState, INTENT_HORIZON, Intent};
use telehand_predictor::{AxisPredictors, ConstantVelocity, Hold, IntentPredictor, Kalman, KalmanConfig};

use crate::clock::Window;
use crate::config::{Lookahead, MasterConfig, PredictorKind, RateFit, Resource, TaskConfig};

/// Where glove samples come from.
pub enum GloveInput {
    /// The synthetic operator running the configured tasks in a loop.
    Synthetic,
    /// A recorded glove stream (replay), played once.
    Recorded(Box<dyn GloveSource + Send>),
    /// A live glove (`master.glove_source` = "ros" or "udp"): samples as they come.
    Live(Box<dyn GloveSource + Send>),
}

/// Operator-side pipeline.
pub struct MasterStage {
    config: MasterConfig,
    /// The run's seed (`run.seed`): the synthetic operator's noise.
    seed: u64,
    input: GloveInput,
    operator: Option<Operator>,
    task_index: usize,
    estimator: IntentEstimator,
    predictor: Box<dyn IntentPredictor + Send>,
    lookahead: Lookahead,
    /// Lookahead in samples used for the last intent.
    pub current_lookahead: usize,
    /// The link's round trip (ns), smoothed; `None` until a state came back.
    rtt_ns_ewma: Option<f64>,
    /// Whether intents carry the predicted trajectory (not for hold, whose
    /// trajectory would only repeat θ).
    sends_horizon: bool,
    /// The robot's response lag as the slave measured it (ns); `None`
    /// until it reported one (then `master.response_lag_ms` stands in).
    pub response_lag_ns: Option<f64>,
    glove_seq: u64,
    intent_seq: u64,
    /// (stamp, estimated θ) of recent samples, for tracking error.
    history: VecDeque<(u64, Vector3<f64>)>,
    /// (glove seq the prediction is for, predicted θ), in that seq's order
    /// (a shrinking lookahead makes a prediction for an earlier sample).
    pending: VecDeque<(u64, Vector3<f64>)>,
    /// Glove samples the estimator rejected, and hand states that failed
    /// validation.
    pub rejected: u64,
    /// |θ̂(t+m) − θ(t+m)| (rad) over recent samples.
    pub prediction_error: Window,
    /// Angle between the robot's object and the operator's intent at the
    /// same instant (rad).
    pub tracking_error: Window,
    /// Round trip from glove sample to hand state back (ms).
    pub round_trip_ms: Window,
}

/// The configured predictor of the three axes: a baseline per axis, or a
/// model file (a three-channel model runs one forward pass for the three).
pub fn make_predictor(config: &MasterConfig) -> Result<Box<dyn IntentPredictor + Send>> {
    let max = config.max_lookahead;
    Ok(match config.predictor {
        PredictorKind::Hold => Box::new(AxisPredictors::replicate(Hold::new(max))),
        // Window and noise settings tuned on the validation split (docs/predictor.md).
        PredictorKind::ConstantVelocity => Box::new(AxisPredictors::replicate(ConstantVelocity::new(6, max)?)),
        PredictorKind::Kalman => Box::new(AxisPredictors::replicate(Kalman::new(KalmanConfig {
            process_noise: 1e-6,
            measurement_noise: 1e-3,
            max_lookahead: max,
            ..KalmanConfig::default()
        })?)),
        kind @ (PredictorKind::AttentionCnn | PredictorKind::Lstm) => {
            let file = Resource::open(&config.model).context("master.model")?;
            // The predictor's errors name the file.
            let p = telehand_predictor::load_intent_predictor_bytes(std::path::Path::new(file.origin()), file.bytes())
                .context("master.model")?;
            if p.name() != kind.as_str() {
                bail!("master.model: {} holds a {} model, but master.predictor is {kind}", file.origin(), p.name());
            }
            p
        }
    })
}

impl MasterStage {
    /// The stage for its section of the configuration (`[master]`), the
    /// run's seed (`run.seed`, for the synthetic operator) and a glove
    /// input.
    pub fn new(config: &MasterConfig, seed: u64, input: GloveInput) -> Result<Self> {
        let mut estimator = IntentEstimator::dexmo_allegro(config.estimator_config()).context("intent estimator")?;
        // The operator's calibration, before prediction: the predictor and
        // the robot see the rotation the operator meant.
        if let Some((_, calibration)) = config.load_calibration()? {
            estimator.set_calibration(calibration.matrix());
        }
        let predictor = make_predictor(config)?;
        Ok(Self {
            lookahead: config.lookahead,
            config: config.clone(),
            seed,
            input,
            operator: None,
            task_index: 0,
            estimator,
            predictor,
            current_lookahead: 0,
            rtt_ns_ewma: None,
            response_lag_ns: None,
            sends_horizon: config.predictor != PredictorKind::Hold,
            glove_seq: 0,
            intent_seq: 0,
            history: VecDeque::with_capacity(512),
            pending: VecDeque::with_capacity(64),
            rejected: 0,
            prediction_error: Window::new(1000),
            tracking_error: Window::new(1000),
            round_trip_ms: Window::new(1000),
        })
    }

    fn start_task(&mut self, now: u64) -> Result<()> {
        let tasks = &self.config.tasks;
        let t: &TaskConfig = &tasks[self.task_index % tasks.len()];
        let profile = OperatorProfile::resolve(&self.config.operator).map_err(|e| anyhow::anyhow!(e))?;
        let mut spec = TaskSpec::new(t.axis)
            .with_duration(t.duration_s)
            .with_rate(self.config.glove_rate_hz)
            .with_task_id(self.task_index as u32);
        spec.start_ns = now;
        let seed = self.seed.wrapping_mul(1_000_003).wrapping_add(self.task_index as u64);
        let object = ObjectSpec::new(t.shape, t.size_m);
        self.operator = Some(Operator::with_motion(profile, object, spec, seed, self.config.motion)?);
        self.task_index += 1;
        // A new grasp: the operator's intent starts again from zero.
        self.estimator.reset();
        self.predictor.reset();
        self.pending.clear();
        Ok(())
    }

    /// Whether a recorded input has run out.
    pub fn is_finished(&self) -> bool {
        matches!(&self.input, GloveInput::Recorded(src) if src.is_exhausted())
    }

    /// What the glove input dropped before the estimator (a live glove's
    /// malformed, late or out-of-order inputs).
    pub fn input_drops(&self) -> telehand_glove::SourceDrops {
        match &self.input {
            GloveInput::Recorded(src) | GloveInput::Live(src) => src.drops(),
            GloveInput::Synthetic => telehand_glove::SourceDrops::default(),
        }
    }

    /// The live glove's descriptor to wait on ([`GloveSource::readable_fd`]).
    pub fn input_readable_fd(&self) -> Option<std::os::fd::RawFd> {
        match &self.input {
            GloveInput::Live(src) => src.readable_fd(),
            _ => None,
        }
    }

    fn next_glove(&mut self, now: u64) -> Result<Option<GloveSample>> {
        if let GloveInput::Recorded(src) | GloveInput::Live(src) = &mut self.input {
            return Ok(src.next_sample_at(now)?);
        }
        loop {
            if self.operator.is_none() {
                self.start_task(now)?;
            }
            if let Some(s) = self.operator.as_mut().expect("started").next_sample()? {
                return Ok(Some(s));
            }
            self.operator = None;
        }
    }

    /// One glove period at `now`: the glove sample (restamped at `now` for
    /// the synthetic operator) and, unless the estimator rejected it, the
    /// intent to send.
    pub fn tick(&mut self, now: u64) -> Result<Option<(GloveSample, Option<Intent>)>> {
        let Some(mut sample) = self.next_glove(now)? else { return Ok(None) };
        if matches!(self.input, GloveInput::Synthetic) {
            sample.header = telehand_msgs::Header { seq: self.glove_seq, stamp_ns: now };
        }
        self.glove_seq += 1;
        let estimate = match self.estimator.step(&sample) {
            Ok(e) => *e,
            Err(_) => {
                self.rejected += 1;
                return Ok(Some((sample, None)));
            }
        };
        let theta = estimate.theta;
        // Prediction error of the predictions made for this sample.
        while let Some(&(seq, predicted)) = self.pending.front() {
            if seq > estimate.seq {
                break;
            }
            self.pending.pop_front();
            if seq == estimate.seq {
                self.prediction_error.push((predicted - theta).norm());
            }
        }

        let m = self.choose_lookahead();
        // One pass for the three axes (or one per axis: baselines, one-channel models).
        self.predictor.push(estimate.stamp_ns, theta.into())?;
        // The jitter filter's output trails the glove by its measured lag:
        // every value sent is taken that much further along the predicted
        // trajectory, so the filter costs the operator no delay (with a
        // predictor; "hold" has no trajectory to take it from).
        let h = self.predictor.max_lookahead().min(INTENT_HORIZON);
        let shift = if self.sends_horizon && h > 0 {
            (estimate.filter_lag_s * self.config.glove_rate_hz).clamp(0.0, (h - 1) as f64)
        } else {
            0.0
        };
        let now_theta = self.predicted_at(theta, shift).unwrap_or(theta);
        let mut estimate = estimate;
        estimate.theta = now_theta;
        estimate.rotation = rodrigues(&now_theta);
        if self.history.len() == self.history.capacity() {
            self.history.pop_front();
        }
        self.history.push_back((estimate.stamp_ns, now_theta));

        let mut predicted = now_theta;
        let mut any = false;
        let mut scored = None;
        if m > 0
            && let Some(v) = self.predicted_at(theta, m as f64 + shift)
        {
            predicted = v;
            any = true;
            scored = self.predictor.predict(m.min(self.predictor.max_lookahead())).map(Vector3::from);
        }
        let mut intent = estimate.to_intent(self.intent_seq);
        intent.omega = self.windowed_rate(estimate.stamp_ns).into();
        self.intent_seq += 1;
        // The whole predicted trajectory, so the slave can take the sample
        // that matches each message's own delay.
        if self.sends_horizon {
            let mut len = 0;
            for k in 1..=h {
                let Some(row) = self.predicted_at(theta, k as f64 + shift) else { break };
                intent.horizon[k - 1] = row.into();
                len = k;
            }
            intent.horizon_len = len as u32;
            intent.horizon_period_ns = (1e9 / self.config.glove_rate_hz).round() as u64;
        }
        if any {
            let r: Matrix3<f64> = rodrigues(&predicted);
            intent.predicted.orientation = quaternion_xyzw(&r);
            intent.theta_predicted = predicted.into();
            intent.lookahead_steps = m as u32;
            intent.lookahead_ns = (m as f64 * 1e9 / self.config.glove_rate_hz) as u64;
            intent.is_predicted = 1;
        }
        // The predictor's own accuracy: its m-step prediction against the
        // estimate m samples on.
        if let Some(v) = scored {
            if self.pending.len() == self.pending.capacity() {
                self.pending.pop_front();
            }
            let target = estimate.seq + m as u64;
            let at = self.pending.partition_point(|&(s, _)| s <= target);
            self.pending.insert(at, (target, v));
        }
        self.current_lookahead = m;
        Ok(Some((sample, Some(intent))))
    }

    /// The predicted θ `x` samples ahead of the estimate `theta` (x ≥ 0,
    /// fractional: linear between the predictor's samples, the estimate
    /// itself at 0); `None` where the predictor has none.
    fn predicted_at(&mut self, theta: Vector3<f64>, x: f64) -> Option<Vector3<f64>> {
        let k = x.floor() as usize;
        let frac = x - k as f64;
        let max = self.predictor.max_lookahead();
        let mut at = |k: usize| -> Option<Vector3<f64>> {
            if k == 0 { Some(theta) } else { self.predictor.predict(k.min(max)).map(Vector3::from) }
        };
        let a = at(k)?;
        if frac < 1e-9 {
            return Some(a);
        }
        let b = at(k + 1)?;
        Some(a + (b - a) * frac)
    }

    /// The goal's angular velocity at `now_ns` (rad/s): the slope at
    /// `now_ns` of the least-squares fit (`master.rate_fit`) to θ over the
    /// samples of the last `master.rate_window_ms`, per axis. A line's slope
    /// is the rate at the window's centre, half the window back; a
    /// parabola's, taken at the newest sample, is the rate there (a line
    /// with fewer than three samples; zero until two are there). With
    /// `master.rate_window_max_ms` above `rate_window_ms`, the parabola's
    /// window adapts to the noise ([`Self::adaptive_rate`]).
    fn windowed_rate(&self, now_ns: u64) -> Vector3<f64> {
        if self.config.rate_fit == RateFit::Quadratic && self.config.rate_window_max_ms > self.config.rate_window_ms {
            self.adaptive_rate(now_ns)
        } else {
            self.fixed_rate(now_ns)
        }
    }

    /// The slope at `now_ns` of the fit over `master.rate_window_ms` alone.
    fn fixed_rate(&self, now_ns: u64) -> Vector3<f64> {
        let window = self.config.rate_window_ms * 1e6;
        let mut sums = RateSums::default();
        for (age, y) in self.rate_samples(now_ns).take_while(|&(age, _)| age <= window) {
            sums.add(age, y);
        }
        match self.config.rate_fit {
            RateFit::Quadratic => sums.parabola().map_or_else(|| sums.line_slope(), |(slope, ..)| slope),
            RateFit::Linear => sums.line_slope(),
        }
    }

    /// The parabola's slope at `now_ns` over the window, per axis, that the
    /// intersection of confidence intervals picks (Katkovnik's ICI rule):
    /// over windows from `master.rate_window_ms` growing by a quarter up to
    /// `master.rate_window_max_ms`, the longest whose slope's interval, ±
    /// `master.rate_ici_gamma` standard errors, still meets every shorter
    /// one's. The noise is the residual of the shortest window's fit. On a
    /// still or steadily turning hand the fits agree and the long window
    /// averages the encoders' noise away; where the turn bends within the
    /// window they part, and the short one, which bends with it, is kept.
    fn adaptive_rate(&self, now_ns: u64) -> Vector3<f64> {
        let max = self.config.rate_window_max_ms * 1e6;
        let mut window = self.config.rate_window_ms * 1e6;
        let mut samples = self.rate_samples(now_ns).peekable();
        let mut sums = RateSums::default();
        // Takes the samples within `window` into the sums; whether the history ran out.
        let mut fill = |sums: &mut RateSums, window: f64| {
            while let Some(&(age, y)) = samples.peek()
                && age <= window
            {
                sums.add(age, y);
                samples.next();
            }
            samples.peek().is_none()
        };
        let mut exhausted = fill(&mut sums, window);
        let mut ici = match Ici::start(&sums, self.config.rate_ici_gamma) {
            Ok(ici) => ici,
            Err(rate) => return rate,
        };
        // Past the history's end a longer window holds the same samples and agrees.
        while !exhausted && window < max {
            window = (window * 1.25).min(max);
            exhausted = fill(&mut sums, window);
            if !ici.meet(&sums) {
                break;
            }
        }
        ici.chosen
    }

    /// The history newest first as (age at `now_ns` in ns, θ less the
    /// newest sample): a fit's constant takes the offset, and the residual's
    /// sums stay small.
    fn rate_samples(&self, now_ns: u64) -> impl Iterator<Item = (f64, Vector3<f64>)> + '_ {
        let newest = self.history.back().map_or(Vector3::zeros(), |&(_, theta)| theta);
        self.history.iter().rev().map(move |(t, theta)| (now_ns.saturating_sub(*t) as f64, theta - newest))
    }

    /// The lookahead m in samples: fixed, or `ceil((RTT/2 + lag) · rate)`
    /// from the link's measured round trip (the one-way delay the intent
    /// suffers plus the robot's response lag), capped at `max_lookahead`.
    /// The link's round trip is the glove-to-state-back time less the time
    /// the slave held the intent before the state left
    /// (`HandState::intent_held_ns`: its state period, not the network).
    fn choose_lookahead(&self) -> usize {
        let max = self.config.max_lookahead;
        match self.lookahead {
            Lookahead::Fixed(m) => m.min(max),
            Lookahead::Auto => {
                let Some(rtt_ns) = self.rtt_ns_ewma else { return 0 };
                let lag_s = self.response_lag_ns.map_or(self.config.response_lag_ms * 1e-3, |l| l * 1e-9);
                let seconds = rtt_ns * 0.5e-9 + lag_s;
                ((seconds * self.config.glove_rate_hz).ceil() as usize).min(max)
            }
        }
    }

    /// A hand state came back over the link at `now`.
    pub fn on_hand_state(&mut self, state: &HandState, now: u64) {
        if state.validate().is_err() {
            self.rejected += 1;
            return;
        }
        if state.intent_stamp_ns > 0 && now > state.intent_stamp_ns {
            let total = now - state.intent_stamp_ns;
            let link = total.saturating_sub(state.intent_held_ns) as f64;
            self.rtt_ns_ewma = Some(self.rtt_ns_ewma.map_or(link, |r| 0.9 * r + 0.1 * link));
            self.round_trip_ms.push(total as f64 * 1e-6);
        }
        if state.response_lag_ns > 0 {
            self.response_lag_ns = Some(state.response_lag_ns as f64);
        }
        // The operator's intent at the instant the robot measured its object.
        let t = state.header.stamp_ns;
        let Some(&(_, theta)) = self.history.iter().rev().find(|(s, _)| *s <= t) else { return };
        let r_intent = rodrigues(&theta);
        let r_object = exp_so3(&Vector3::from(state.object_rotation));
        self.tracking_error.push(log_so3(&(r_intent.transpose() * r_object)).norm());
    }
}

/// Sums for least-squares fits of y (per axis) against t, the samples' time
/// before now (s): of t^k (k = 0..4), of y t^k (k = 0..2) and of y².
#[derive(Default)]
struct RateSums {
    s: [f64; 5],
    sy: [Vector3<f64>; 3],
    syy: Vector3<f64>,
}

impl RateSums {
    /// Adds the sample `age_ns` before now.
    fn add(&mut self, age_ns: f64, y: Vector3<f64>) {
        let t = -age_ns * 1e-9;
        let mut p = 1.0;
        for k in 0..5 {
            self.s[k] += p;
            if k < 3 {
                self.sy[k] += y * p;
            }
            p *= t;
        }
        self.syy += y.component_mul(&y);
    }

    fn count(&self) -> f64 {
        self.s[0]
    }

    /// The parabola's slope at t = 0 (its linear coefficient), that slope's
    /// variance per unit noise, and the residual sum of squares, per axis;
    /// `None` below three samples or for a singular fit.
    fn parabola(&self) -> Option<(Vector3<f64>, f64, Vector3<f64>)> {
        let (s, sy) = (&self.s, &self.sy);
        if s[0] < 3.0 {
            return None;
        }
        let inv = Matrix3::new(s[0], s[1], s[2], s[1], s[2], s[3], s[2], s[3], s[4]).try_inverse()?;
        let beta = |k: usize| sy[0] * inv[(k, 0)] + sy[1] * inv[(k, 1)] + sy[2] * inv[(k, 2)];
        let (b0, b1, b2) = (beta(0), beta(1), beta(2));
        let rss = (self.syy - b0.component_mul(&sy[0]) - b1.component_mul(&sy[1]) - b2.component_mul(&sy[2]))
            .map(|x| x.max(0.0));
        (b1.iter().all(|x| x.is_finite()) && inv[(1, 1)].is_finite()).then_some((b1, inv[(1, 1)], rss))
    }

    /// The line's slope; zero below two samples.
    fn line_slope(&self) -> Vector3<f64> {
        let (s, sy) = (&self.s, &self.sy);
        let d = s[0] * s[2] - s[1] * s[1];
        if s[0] < 2.0 || d <= 0.0 { Vector3::zeros() } else { (sy[1] * s[0] - sy[0] * s[1]) / d }
    }
}

/// The running intersection of the windows' confidence intervals of the
/// rate, per axis ([`MasterStage::adaptive_rate`]).
struct Ici {
    gamma: f64,
    /// The noise variance, from the shortest window's residual.
    noise: Vector3<f64>,
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    /// The slope of the longest window whose interval still meets.
    chosen: Vector3<f64>,
    open: [bool; 3],
}

impl Ici {
    /// The intersection from the shortest window's fit, or the rate to send
    /// where that window has too few samples for a residual: a parabola's
    /// slope through three, else the line's.
    fn start(sums: &RateSums, gamma: f64) -> std::result::Result<Self, Vector3<f64>> {
        let Some((slope, var, rss)) = sums.parabola() else { return Err(sums.line_slope()) };
        if sums.count() < 4.0 {
            return Err(slope);
        }
        let noise = rss / (sums.count() - 3.0);
        let infinite = Vector3::repeat(f64::INFINITY);
        let mut ici = Self { gamma, noise, lo: -infinite, hi: infinite, chosen: slope, open: [true; 3] };
        ici.meet_fit(slope, var);
        Ok(ici)
    }

    /// Meets a longer window's interval: an axis whose intervals still meet
    /// takes its slope, one whose do not keeps its last and closes; whether
    /// any axis is still open.
    fn meet(&mut self, sums: &RateSums) -> bool {
        match sums.parabola() {
            Some((slope, var, _)) => self.meet_fit(slope, var),
            None => self.open = [false; 3],
        }
        self.open.contains(&true)
    }

    fn meet_fit(&mut self, slope: Vector3<f64>, var: f64) {
        for a in 0..3 {
            if !self.open[a] {
                continue;
            }
            let half = self.gamma * (self.noise[a] * var).sqrt();
            self.lo[a] = self.lo[a].max(slope[a] - half);
            self.hi[a] = self.hi[a].min(slope[a] + half);
            if self.lo[a] > self.hi[a] {
                self.open[a] = false;
            } else {
                self.chosen[a] = slope[a];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    fn state_back(intent_stamp_ns: u64, intent_held_ns: u64) -> HandState {
        HandState { intent_stamp_ns, intent_held_ns, ..HandState::default() }
    }

    /// The auto lookahead covers the link's one-way delay plus the response
    /// lag: the time the slave held the intent before its state left is
    /// not link delay and is taken out; the raw round trip is still reported.
    #[test]
    fn auto_lookahead_comes_from_the_links_round_trip() {
        let config = Config::default().master; // lookahead "auto", first guess of the lag 20 ms, 100 Hz
        assert_eq!(config.lookahead, Lookahead::Auto);
        assert_eq!((config.response_lag_ms, config.glove_rate_hz), (20.0, 100.0));
        let mut master = MasterStage::new(&config, 7, GloveInput::Synthetic).unwrap();
        assert_eq!(master.choose_lookahead(), 0, "no round trip measured yet");
        let t0 = 1_000_000_000;
        // back 46 ms after the glove sample, of which the slave held it 8 ms:
        // link round trip 38 ms, one way 19 ms, + 20 ms lag = 3.9 samples -> 4
        // (the whole 46 ms would give 23 + 20 = 4.3 -> 5)
        master.on_hand_state(&state_back(t0, 8_000_000), t0 + 46_000_000);
        assert_eq!(master.choose_lookahead(), 4);
        assert!((master.round_trip_ms.percentile(50.0) - 46.0).abs() < 1e-9);
        // the slave's measured response lag replaces the guess: 19 + 35 ms -> 6
        let measured = HandState { response_lag_ns: 35_000_000, ..state_back(t0, 8_000_000) };
        master.rtt_ns_ewma = None;
        master.on_hand_state(&measured, t0 + 46_000_000);
        assert_eq!(master.choose_lookahead(), 6);
        // a hold longer than the round trip (clock skew between hosts)
        // counts as no link delay: the lag alone, 2 samples
        let mut m2 = MasterStage::new(&config, 7, GloveInput::Synthetic).unwrap();
        m2.on_hand_state(&state_back(t0, 90_000_000), t0 + 46_000_000);
        assert_eq!(m2.choose_lookahead(), 2);
    }

    /// The intent's ω on a turn that speeds up at a steady rate, θ(t) =
    /// θ0 + b t + c t²: the parabola's slope at the newest sample is the
    /// analytic rate there, b + 2 c t; the line's is the rate half the
    /// window back (exact on a parabola sampled evenly); with two samples
    /// the fit is a line through them, with one there is no rate.
    #[test]
    fn the_intents_rate_is_the_slope_at_the_newest_sample() {
        let (b, c) = (Vector3::new(0.8, -0.5, 0.0), Vector3::new(3.0, 0.0, 2.0));
        let theta = |t: f64| Vector3::new(0.1, 0.0, -0.2) + b * t + c * t * t;
        let rate = |fit: RateFit, samples: usize| {
            let mut config = Config::default().master;
            assert_eq!((config.rate_fit, config.rate_window_ms), (RateFit::Quadratic, 150.0));
            // The fixed window (the adaptive one: the next test).
            (config.rate_fit, config.rate_window_ms, config.rate_window_max_ms) = (fit, 60.0, 0.0);
            let mut master = MasterStage::new(&config, 7, GloveInput::Synthetic).unwrap();
            let stamp = |k: usize| 2_000_000_000 + k as u64 * 10_000_000;
            for k in 0..samples {
                master.history.push_back((stamp(k), theta(stamp(k) as f64 * 1e-9)));
            }
            master.windowed_rate(stamp(samples - 1))
        };
        let now = (2_000_000_000u64 + 19 * 10_000_000) as f64 * 1e-9;
        let quadratic = rate(RateFit::Quadratic, 20);
        assert!((quadratic - (b + 2.0 * c * now)).norm() < 1e-9, "{quadratic:?}");
        // 60 ms back to now holds 7 samples: the line's slope is the rate 30 ms back.
        let linear = rate(RateFit::Linear, 20);
        assert!((linear - (b + 2.0 * c * (now - 0.03))).norm() < 1e-9, "{linear:?}");
        assert!((quadratic - linear).norm() > 0.15, "the line trails by 0.03 s x 2c");
        let now2 = (2_000_000_000u64 + 10_000_000) as f64 * 1e-9;
        let two = rate(RateFit::Quadratic, 2);
        assert!((two - (theta(now2) - theta(now2 - 0.01)) / 0.01).norm() < 1e-6, "{two:?}");
        assert_eq!(rate(RateFit::Quadratic, 1), Vector3::zeros());
    }

    /// The adaptive window against analytic rates: exact on a parabola
    /// (every window agrees), the short window's answer just after a turn
    /// stops (the long ones still hold the turn), and on a steady turn
    /// under white noise the rate's error is the long window's, well under
    /// the short one's.
    #[test]
    fn the_rates_window_grows_with_the_noise_and_shrinks_at_a_bend() {
        let master = |max_ms: f64| {
            let mut config = Config::default().master;
            (config.rate_window_ms, config.rate_window_max_ms, config.rate_ici_gamma) = (100.0, max_ms, 2.0);
            MasterStage::new(&config, 7, GloveInput::Synthetic).unwrap()
        };
        let stamp = |k: usize| 2_000_000_000 + k as u64 * 10_000_000;
        let feed =
            |m: &mut MasterStage, theta: &dyn Fn(f64) -> Vector3<f64>, noise: &mut dyn FnMut() -> f64, k: usize| {
                if m.history.len() == m.history.capacity() {
                    m.history.pop_front();
                }
                let t = stamp(k);
                let e = Vector3::new(noise(), noise(), noise());
                m.history.push_back((t, theta(t as f64 * 1e-9) + e));
                m.windowed_rate(t)
            };
        // A parabola: every window's fit is exact.
        let (b, c) = (Vector3::new(0.8, -0.5, 0.0), Vector3::new(3.0, 0.0, 2.0));
        let parabola = |t: f64| b * t + c * t * t;
        let mut m = master(300.0);
        let mut rate = Vector3::zeros();
        for k in 0..40 {
            rate = feed(&mut m, &parabola, &mut || 0.0, k);
        }
        let now = stamp(39) as f64 * 1e-9;
        assert!((rate - (b + 2.0 * c * now)).norm() < 1e-6, "{rate:?}");

        // Gaussian noise of 2 mrad (splitmix64, Box-Muller).
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = move || {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut gaussian = move || {
            let (u, v) = (uniform().max(1e-300), uniform());
            0.002 * (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        };
        // A turn at 2 rad/s that stops at 2.2 s, 12 samples (120 ms) before
        // the rate is read: past the 100 ms window, within the 300 ms one.
        // Squared error of the rate then, over 100 draws of the noise.
        let stop = |t: f64| Vector3::repeat(2.0 * (t.min(2.2) - 2.0));
        let (mut ea, mut ef, mut el) = (0.0, 0.0, 0.0);
        for _ in 0..100 {
            let (mut adaptive, mut fixed, mut long) = (master(300.0), master(0.0), master(0.0));
            long.config.rate_window_ms = 300.0;
            let (mut a, mut f, mut l) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
            for k in 0..=32 {
                let e: Vec<f64> = (0..3).map(|_| gaussian()).collect();
                let mut draw = e.into_iter().cycle();
                let mut n = || draw.next().unwrap();
                (a, f, l) = (
                    feed(&mut adaptive, &stop, &mut n, k),
                    feed(&mut fixed, &stop, &mut n, k),
                    feed(&mut long, &stop, &mut n, k),
                );
            }
            (ea, ef, el) = (ea + a.norm_squared(), ef + f.norm_squared(), el + l.norm_squared());
        }
        // The long window still bends with the turn; the adaptive one,
        // like the short one, has only the noise.
        assert!(el > 4.0 * ef, "300 ms {el} against 100 ms {ef}");
        assert!(ea < 2.0 * ef, "adaptive {ea}, fixed 100 ms {ef}, fixed 300 ms {el}");

        // A steady turn under noise: error RMS over 2000 samples per axis.
        let steady = |t: f64| Vector3::new(0.4 * t, -0.2 * t, 0.0);
        let truth = Vector3::new(0.4, -0.2, 0.0);
        let (mut adaptive, mut fixed, mut long) = (master(300.0), master(0.0), master(0.0));
        long.config.rate_window_ms = 300.0;
        let (mut ea, mut ef, mut el) = (0.0, 0.0, 0.0);
        for k in 0..2000 {
            let e: Vec<f64> = (0..3).map(|_| gaussian()).collect();
            let mut draw = e.into_iter().cycle();
            let mut n = || draw.next().unwrap();
            let (a, f, l) = (
                feed(&mut adaptive, &steady, &mut n, k),
                feed(&mut fixed, &steady, &mut n, k),
                feed(&mut long, &steady, &mut n, k),
            );
            if k >= 40 {
                ea += (a - truth).norm_squared();
                ef += (f - truth).norm_squared();
                el += (l - truth).norm_squared();
            }
        }
        // The parabola's slope at its end over 10 vs 30 samples: its noise
        // falls as n^-3/2, by about 5 times.
        assert!(el < 0.1 * ef, "the 300 ms window's noise {el} against the 100 ms one's {ef}");
        assert!(ea < 0.35 * ef, "adaptive {ea}, fixed 100 ms {ef}, fixed 300 ms {el}");
    }

    /// The lag (ms) of `sent` behind `truth` (both per glove sample, 10 ms
    /// apart): the shift from −30 to 60 ms, in 0.5 ms steps, with the least
    /// residual of `sent(t) = k · truth(t − shift) + c` (truth linearly
    /// interpolated), over the samples from `from` on.
    fn lag_ms(sent: &[f64], truth: &[f64], from: usize) -> f64 {
        let at = |x: f64| {
            let i = (x.floor() as usize).min(truth.len() - 2);
            truth[i] + (truth[i + 1] - truth[i]) * (x - i as f64)
        };
        let mut best = (f64::MAX, 0.0);
        for step in -60..=120 {
            let shift = step as f64 * 0.5;
            let pairs: Vec<(f64, f64)> = (from..sent.len())
                .filter_map(|i| {
                    let x = i as f64 - shift / 10.0;
                    (x >= 0.0 && x <= (truth.len() - 1) as f64).then(|| (at(x), sent[i]))
                })
                .collect();
            let n = pairs.len() as f64;
            let (mx, my) = (pairs.iter().map(|p| p.0).sum::<f64>() / n, pairs.iter().map(|p| p.1).sum::<f64>() / n);
            let sxy: f64 = pairs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
            let sxx: f64 = pairs.iter().map(|p| (p.0 - mx).powi(2)).sum();
            let k = sxy / sxx;
            let res: f64 = pairs.iter().map(|p| (p.1 - my - k * (p.0 - mx)).powi(2)).sum::<f64>() / n;
            if res < best.0 {
                best = (res, shift);
            }
        }
        best.1
    }

    /// The jitter filter's lag is taken back where a predictor runs: the θ
    /// each intent carries follows the operator's true rotation (the
    /// synthetic operator's truth, mirrored into the hand's frame) with
    /// almost no lag, where with "hold" it trails by the filter's measured
    /// lag.
    #[test]
    fn the_jitter_filters_lag_is_taken_back_along_the_prediction() {
        use telehand_glove::{Axis, ObjectSpec, Operator, OperatorProfile, Shape, TaskSpec};
        let run = |predictor: PredictorKind| {
            let mut config = Config::default().master;
            assert_eq!(
                config.estimator_config().jitter,
                telehand_intent::JitterConfig::TELEOPD,
                "the daemon's configuration filters as JitterConfig::TELEOPD says"
            );
            config.predictor = predictor;
            config.lookahead = Lookahead::Fixed(0);
            let mut profile = OperatorProfile::by_name("steady").unwrap();
            profile.tremor_amp = 0.0;
            let task = TaskSpec { start_ns: 1_000_000_000, ..TaskSpec::new(Axis::Z).with_duration(6.0) };
            let prompts = [(0.0, 0.35), (2.0, -0.2), (4.0, 0.1)];
            let operator = Operator::scripted(profile, ObjectSpec::new(Shape::Cube, 0.055), task, 3, &prompts).unwrap();
            let mut master = MasterStage::new(&config, 7, GloveInput::Recorded(Box::new(operator))).unwrap();
            let binding = telehand_intent::Binding::dexmo_to_allegro();
            let (mut sent, mut truth, mut filter_lags) = (Vec::new(), Vec::new(), Vec::new());
            let mut now = 1_000_000_000;
            while let Some((glove, intent)) = master.tick(now).unwrap() {
                now += 10_000_000;
                let Some(intent) = intent else { continue };
                sent.push(intent.theta[2]);
                truth.push(binding.mirror_rotation(&Vector3::from(glove.truth_rotation))[2]);
                filter_lags.push(master.estimator.estimate().filter_lag_s);
            }
            let mean_lag = filter_lags[50..].iter().sum::<f64>() / (filter_lags.len() - 50) as f64;
            (lag_ms(&sent, &truth, 50), mean_lag * 1e3)
        };
        let (hold_lag, filter_ms) = run(PredictorKind::Hold);
        let (cv_lag, _) = run(PredictorKind::ConstantVelocity);
        eprintln!("hold {hold_lag} ms, constant velocity {cv_lag} ms, the filter's measured lag {filter_ms:.1} ms");
        assert!(filter_ms > 3.0, "the filter lags by {filter_ms:.1} ms");
        assert!((hold_lag - filter_ms).abs() < 0.5 * filter_ms, "hold: {hold_lag} ms, filter {filter_ms:.1} ms");
        assert!(cv_lag.abs() < 0.3 * filter_ms, "constant velocity: {cv_lag} ms, filter {filter_ms:.1} ms");
    }

    /// `master.motion` drives the synthetic operator: the steady profile's
    /// moves and waits hold still between moves, via-points pass most of
    /// their points with speed, so the operator's true rotation is still
    /// (under 0.05 rad/s over 50 ms) over far less of a via-points task.
    #[test]
    fn the_synthetic_operator_moves_as_master_motion_says() {
        use telehand_glove::MotionModel;
        let still = |motion: MotionModel| {
            let mut config = Config::default().master;
            assert_eq!(config.motion, MotionModel::MoveAndWait, "the default is the profiles' own");
            config.motion = motion;
            let mut master = MasterStage::new(&config, 7, GloveInput::Synthetic).unwrap();
            let axis = config.tasks[0].axis.index();
            let (mut truth, mut now) = (Vec::new(), 1_000_000_000u64);
            while truth.len() < 800 {
                if let Some((glove, _)) = master.tick(now).unwrap() {
                    truth.push(glove.truth_rotation[axis]);
                }
                now += 10_000_000;
            }
            let k = 5;
            let still = (k..truth.len()).filter(|&i| ((truth[i] - truth[i - k]) / 0.05).abs() < 0.05).count();
            still as f64 / (truth.len() - k) as f64
        };
        let (waits, via) = (still(MotionModel::MoveAndWait), still(MotionModel::ViaPoints));
        assert!(waits > 0.2 && via < 0.5 * waits, "still {waits:.2} of move-and-wait, {via:.2} of via-points");
    }

    /// `master.operator = "fast#77"` runs the personalised operator (the
    /// fast profile varied by seed 77): its motion is its own, not the fast
    /// profile's, and the same on every run.
    #[test]
    fn a_personalised_operator_drives_the_master() {
        let truths = |operator: &str| {
            let mut config = Config::default().master;
            config.operator = operator.into();
            config.validate().unwrap();
            let mut master = MasterStage::new(&config, 7, GloveInput::Synthetic).unwrap();
            let (mut truth, mut now) = (Vec::new(), 1_000_000_000u64);
            while truth.len() < 600 {
                if let Some((glove, _)) = master.tick(now).unwrap() {
                    truth.push(glove.truth_rotation);
                }
                now += 10_000_000;
            }
            truth
        };
        let (fast, personal) = (truths("fast"), truths("fast#77"));
        assert_eq!(personal, truths("fast#77"), "deterministic");
        let apart =
            fast.iter().zip(&personal).flat_map(|(a, b)| (0..3).map(|i| (a[i] - b[i]).abs())).fold(0.0, f64::max);
        assert!(apart > 0.05, "fast#77 moved as fast does ({apart:.3} rad apart at most)");
    }

    /// Every prediction is scored when the sample it was for arrives, also
    /// when the lookahead shrinks and a later intent predicts an earlier
    /// sample than the one before it did.
    #[test]
    fn every_prediction_is_scored_when_the_lookahead_changes() {
        let mut config = Config::default().master;
        config.predictor = PredictorKind::ConstantVelocity;
        let mut master = MasterStage::new(&config, 7, GloveInput::Synthetic).unwrap();
        let mut targets = Vec::new();
        let mut last_seq = 0;
        let mut now = 1_000_000_000;
        for (ticks, m) in [(40, 8), (30, 3), (30, 6), (30, 1)] {
            master.lookahead = Lookahead::Fixed(m);
            for _ in 0..ticks {
                now += 10_000_000;
                let Some((_, Some(intent))) = master.tick(now).unwrap() else { continue };
                if intent.is_predicted == 1 {
                    targets.push(intent.glove_seq + u64::from(intent.lookahead_steps));
                }
                last_seq = intent.glove_seq;
            }
        }
        let due = targets.iter().filter(|&&t| t <= last_seq).count();
        assert!(due > 100, "{due} predictions due");
        assert_eq!(master.prediction_error.len(), due, "predictions scored");
    }
}
