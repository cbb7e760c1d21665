//! The encoders' jitter filter: an adaptive low-pass on all encoders
//! together, before the estimator differences them.
//!
//! Why the estimator needs one: the glove-grasp twist is the encoder step
//! `Δq` through a least-squares map `A(q)` that depends on the
//! configuration, and is ill-conditioned where fingers rest on their stops.
//! With a constant map the integral `Σ A Δq` would telescope to
//! `A (q_N − q_0)` and encoder noise could never accumulate; with `A`
//! moving with the noise itself it does not telescope, and the integral
//! random-walks by about `σ² √N |∂A/∂q|`: quadratic in the noise. An
//! operator whose encoders read 6 mrad of noise (three times the usual)
//! drifts 0.1-0.3 rad about the axes they never turn within 20 s
//! (docs/fidelity-notes.md).
//!
//! The filter is the "1€ filter" of Casiez, Roussel and Vogel (CHI 2012),
//! the usual remedy for jitter in hand tracking, in its vector form: one
//! cutoff for all eleven encoders, `f_c = min_cutoff + speed_gain · |q̇̂|`,
//! with `q̇̂` the rate at which the encoders leave the filter's output
//! (`(q − q̂_prev)/dt`, as in the 1€ filter) low-passed at `speed_cutoff`. Still hands
//! get the low cutoff (the noise is what moves them); moving hands get a
//! high one (little lag). One cutoff for every encoder keeps the fingers'
//! motion the rigid motion the operator made: a per-encoder cutoff lags
//! each joint by its own amount, which reads as a rotation about the other
//! axes.
//!
//! With a speed floor (`speed_floor_rise`), the cutoff rises with the speed
//! *above* the speed the encoders show at rest. The rate that sets the
//! cutoff is the input leaving the output, so on a still hand it is the
//! noise's own: 6 mrad of noise on eleven encoders reads about 0.2 rad/s,
//! which held the noisy operator's filter near 3.7 Hz instead of 1 Hz and
//! let its noise through. The floor follows the speed down at once and up
//! by at most `speed_floor_rise` per second, so it settles on the noise's
//! speed while the hand rests and stays there through a motion.
//!
//! How fast the filter opens at a motion's onset is the rate's own
//! low-pass: at `speed_cutoff = 1` Hz (the 1€ filter's usual), the cutoff
//! takes a time constant of 160 ms to rise, and a turn from rest passed the
//! filter 160 ms late until then (on MuJoCo through the whole pipeline, the
//! steady operator's cubes about z trailed by 16-22 ms). A faster rate
//! (3 Hz, 53 ms) also reads the noise faster: its excursions above the
//! floor, which sits at their low end, open the filter on a still hand. So
//! the cutoff rises only with the speed above `(1 + speed_floor_margin)`
//! times the floor: a margin as a share of the noise's own speed, which
//! scales with the noise (a steady glove's floor is a third of a noisy
//! one's) and is small beside any motion (docs/fidelity-notes.md, stop 43).
//!
//! The filter starts at its first sample, noise and all, and its output
//! settles onto the hand's rest pose over its time constant (160 ms at
//! 1 Hz). The estimator would integrate that settling as a turn the
//! operator never made, an offset that stays in θ: on a noisy glove's
//! grasp 0.04-0.05 rad, most of the holds its estimate missed. So for
//! `settle_s` after a (re)start, while the hand is still, the output is
//! settling ([`JitterFilter::settling`]) and the estimator holds θ; the
//! first motion ends it at once. At the start the rate itself rises from
//! zero to the noise's speed over its own settling (three time constants),
//! and a floor taken then sat below the noise and read it as motion (the
//! cutoff 2.8 Hz over the first tenth of a second, and the settling ended
//! at once); until the rate settles, the floor follows it up at once and
//! the hand counts as still. Telling a still hand needs the floor: without
//! one (`speed_floor_rise = 0`) the noise's speed is motion and the
//! settling ends at the first sample (docs/fidelity-notes.md, stop 44).

use serde::{Deserialize, Serialize};

/// Configuration of [`JitterFilter`]; `min_cutoff_hz = 0` turns it off.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JitterConfig {
    /// Cutoff (Hz) while the hand is still; 0 = no filter.
    pub min_cutoff_hz: f64,
    /// Cutoff added per rad/s of the encoders' rate (the norm over all
    /// encoders), Hz per (rad/s).
    pub speed_gain: f64,
    /// Cutoff (Hz) of the rate estimate that sets the cutoff.
    pub speed_cutoff_hz: f64,
    /// How fast (rad/s per second) the speed floor may rise: the cutoff
    /// rises with the speed above a floor that follows the speed down at
    /// once and up at this rate (see the module's text); 0: no floor.
    pub speed_floor_rise: f64,
    /// A margin above the floor, as a share of it: the cutoff rises with the
    /// speed above `(1 + speed_floor_margin) · floor`, so the noise's own
    /// fluctuations about its floor do not open the filter (0: none; only
    /// with a floor).
    pub speed_floor_margin: f64,
    /// How long (s) after the filter (re)starts its output may settle onto
    /// a still hand before the estimator integrates it (0: from the first
    /// sample). The filter starts at its first sample, noise and all, and
    /// settles onto the hand's rest pose over its time constant; integrated,
    /// that settling is a turn the operator never made, and it stays in θ
    /// as an offset (see the module's text). While the filter settles
    /// ([`JitterFilter::settling`]) the estimator holds θ where it is (at
    /// zero from the start); the first motion ends it at once. Needs the
    /// speed floor ([`JitterConfig::speed_floor_rise`]) to tell a still hand.
    pub settle_s: f64,
}

impl JitterConfig {
    /// No filter (the paper's estimator).
    pub const OFF: JitterConfig = JitterConfig {
        min_cutoff_hz: 0.0,
        speed_gain: 0.0,
        speed_cutoff_hz: 1.0,
        speed_floor_rise: 0.0,
        speed_floor_margin: 0.0,
        settle_s: 0.0,
    };

    /// The filter the daemon ships (`master.jitter_*` in config/teleopd.toml;
    /// `teleopd`'s configuration tests hold the two equal): 1 Hz still,
    /// rising by 15 Hz per rad/s above twice the speed floor, which rises by
    /// at most 0.05 rad/s per second; the rate that sets the cutoff is
    /// low-passed at 3 Hz; θ held for up to 0.5 s while a still hand's
    /// output settles (see the module's text).
    pub const TELEOPD: JitterConfig = JitterConfig {
        min_cutoff_hz: 1.0,
        speed_gain: 15.0,
        speed_cutoff_hz: 3.0,
        speed_floor_rise: 0.05,
        speed_floor_margin: 1.0,
        settle_s: 0.5,
    };

    /// Whether the filter runs.
    pub fn is_on(&self) -> bool {
        self.min_cutoff_hz > 0.0
    }
}

impl Default for JitterConfig {
    fn default() -> Self {
        Self::OFF
    }
}

/// The one-pole smoothing factor of a cutoff `fc` (Hz) over a step `dt`
/// (s): `1 − exp(−2π fc dt)`, the exact discretisation of `τ ẏ = x − y`.
fn alpha(fc: f64, dt: f64) -> f64 {
    1.0 - (-std::f64::consts::TAU * fc * dt).exp()
}

/// The vector 1€ filter over `N` channels (see the module's text).
#[derive(Clone, Debug)]
pub struct JitterFilter<const N: usize> {
    config: JitterConfig,
    value: Option<[f64; N]>,
    rate: [f64; N],
    cutoff_hz: f64,
    /// Running sums (forgetting over [`LAG_WINDOW_S`]) of `(x − y)·ẏ` and
    /// `ẏ·ẏ` for [`JitterFilter::measured_lag_s`].
    lag_num: f64,
    lag_den: f64,
    /// The speed floor (rad/s; `None` before the first rate).
    floor: Option<f64>,
    /// Time (s) since the first sample.
    since_start_s: f64,
    /// Whether the speed has risen above the floor (and margin) since the
    /// first sample.
    moved: bool,
}

/// The window (s, an exponential forgetting time) over which
/// [`JitterFilter::measured_lag_s`] is measured.
pub const LAG_WINDOW_S: f64 = 1.0;

impl<const N: usize> JitterFilter<N> {
    /// A filter that starts at its first sample.
    pub fn new(config: JitterConfig) -> Self {
        Self {
            config,
            value: None,
            rate: [0.0; N],
            cutoff_hz: config.min_cutoff_hz,
            lag_num: 0.0,
            lag_den: 0.0,
            floor: None,
            since_start_s: 0.0,
            moved: false,
        }
    }

    /// Forget the past: the next sample is taken as it is (the measured
    /// lag is kept: it describes the filter, not the motion).
    pub fn reset(&mut self) {
        self.value = None;
        self.rate = [0.0; N];
        self.cutoff_hz = self.config.min_cutoff_hz;
        self.floor = None;
        self.since_start_s = 0.0;
        self.moved = false;
    }

    /// Whether the output is still settling from the first sample onto a
    /// still hand: within [`JitterConfig::settle_s`] of it, with no motion
    /// since. False when off.
    pub fn settling(&self) -> bool {
        self.config.is_on() && self.since_start_s < self.config.settle_s && !self.moved
    }

    /// How long (s) the rate estimate takes to settle from its start at
    /// zero: three of its time constants. Until then the speed it reads is
    /// still rising toward the noise's own, and the floor follows it up.
    fn rate_settle_s(&self) -> f64 {
        3.0 / (std::f64::consts::TAU * self.config.speed_cutoff_hz)
    }

    /// How far (s) the output has trailed the input over the last
    /// [`LAG_WINDOW_S`], measured: the least-squares `L` of
    /// `x(t) ≈ y(t + L) ≈ y(t) + L ẏ(t)` over every channel, so samples
    /// weigh by the output's speed (a still hand says nothing of the lag;
    /// moving ones, where the lag matters, say most). 0 when off or before
    /// any motion.
    pub fn measured_lag_s(&self) -> f64 {
        if self.lag_den <= 1e-12 { 0.0 } else { (self.lag_num / self.lag_den).max(0.0) }
    }

    /// The cutoff (Hz) the last sample was filtered with.
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// The filter's lag (s) for a ramp at the last sample's cutoff and step
    /// `dt`: `dt (1 − α) / α`, which tends to `1 / (2π f_c)`. 0 when off.
    pub fn lag_s(&self, dt: f64) -> f64 {
        if !self.config.is_on() || dt <= 0.0 {
            return 0.0;
        }
        let a = alpha(self.cutoff_hz, dt);
        dt * (1.0 - a) / a
    }

    /// One sample `x`, `dt` (s) after the previous one; the filtered value.
    /// Off, or at the first sample, `x` itself.
    pub fn step(&mut self, x: &[f64; N], dt: f64) -> [f64; N] {
        if !self.config.is_on() {
            return *x;
        }
        let Some(mut y) = self.value else {
            self.value = Some(*x);
            return *x;
        };
        if dt > 0.0 {
            let a_rate = alpha(self.config.speed_cutoff_hz, dt);
            let mut speed2 = 0.0;
            for i in 0..N {
                let r = (x[i] - y[i]) / dt;
                self.rate[i] += a_rate * (r - self.rate[i]);
                speed2 += self.rate[i] * self.rate[i];
            }
            let speed = speed2.sqrt();
            self.since_start_s += dt;
            let moving = if self.config.speed_floor_rise > 0.0 {
                // The rate starts at zero and rises to the noise's speed
                // over its own settling; a floor taken at its start would
                // sit below the noise and read it as motion. Until it
                // settles the floor follows it up at once.
                let rising = self.since_start_s < self.rate_settle_s();
                let floor = match self.floor {
                    None => speed,
                    Some(f) if rising => f.max(speed),
                    Some(f) => speed.min(f + self.config.speed_floor_rise * dt),
                };
                self.floor = Some(floor);
                if rising { 0.0 } else { (speed - (1.0 + self.config.speed_floor_margin) * floor).max(0.0) }
            } else {
                speed
            };
            self.moved |= moving > 0.0;
            self.cutoff_hz = self.config.min_cutoff_hz + self.config.speed_gain * moving;
            let a = alpha(self.cutoff_hz, dt);
            let keep = (-dt / LAG_WINDOW_S).exp();
            let (mut num, mut den) = (0.0, 0.0);
            for i in 0..N {
                let step = a * (x[i] - y[i]);
                y[i] += step;
                let speed = step / dt;
                num += (x[i] - y[i]) * speed;
                den += speed * speed;
            }
            self.lag_num = keep * self.lag_num + num;
            self.lag_den = keep * self.lag_den + den;
        }
        self.value = Some(y);
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.01;

    /// With no speed gain the filter is the one-pole low-pass: its step
    /// response is `1 − exp(−2π f_c t)` at the samples (analytic).
    #[test]
    fn without_speed_gain_the_step_response_is_the_one_pole_s() {
        let fc = 3.0;
        let mut f = JitterFilter::<2>::new(JitterConfig { min_cutoff_hz: fc, ..JitterConfig::OFF });
        f.step(&[0.0, 0.0], DT);
        for k in 1..=100 {
            let y = f.step(&[1.0, -2.0], DT);
            let t = k as f64 * DT;
            let want = 1.0 - (-std::f64::consts::TAU * fc * t).exp();
            assert!((y[0] - want).abs() < 1e-12, "t {t}: {} vs {want}", y[0]);
            assert!((y[1] + 2.0 * want).abs() < 1e-12);
        }
    }

    /// A ramp at rate v lags by `dt (1 − α)/α` once settled, as `lag_s`
    /// says (the exact one-pole's; about `1/(2π f_c)` for `f_c dt ≪ 1`),
    /// and the ramp raises the cutoff by `speed_gain` per rad/s.
    #[test]
    fn a_ramp_lags_by_the_cutoffs_time_constant() {
        let cfg = JitterConfig { min_cutoff_hz: 1.0, speed_gain: 10.0, ..JitterConfig::OFF };
        let mut f = JitterFilter::<1>::new(cfg);
        let v = 0.5; // rad/s
        let mut y = [0.0];
        for k in 0..2000 {
            y = f.step(&[v * k as f64 * DT], DT);
        }
        let x = v * 1999.0 * DT;
        let lag = (x - y[0]) / v;
        // The rate that sets the cutoff is the input's leaving the output,
        // `(x − y_prev)/dt = v (1 + L/dt)`, as in the 1€ filter.
        let fc = 1.0 + 10.0 * v * (1.0 + f.lag_s(DT) / DT);
        assert!((f.cutoff_hz() - fc).abs() < 1e-6, "cutoff {} vs {fc}", f.cutoff_hz());
        assert!((lag - f.lag_s(DT)).abs() < 1e-9, "lag {lag} vs {}", f.lag_s(DT));
        // The online measurement reads the same lag off the motion alone.
        assert!((f.measured_lag_s() - lag).abs() < 0.02 * lag, "measured {} vs {lag}", f.measured_lag_s());
    }

    /// A sinusoid through a fixed cutoff: the measured lag is the one-pole's
    /// group delay at that frequency, `atan(f / f_c) / (2π f)` (analytic).
    #[test]
    fn the_measured_lag_is_the_group_delay_of_a_sinusoid() {
        let fc = 5.0;
        let mut f = JitterFilter::<1>::new(JitterConfig { min_cutoff_hz: fc, ..JitterConfig::OFF });
        let hz = 0.5;
        for k in 0..3000 {
            f.step(&[(std::f64::consts::TAU * hz * k as f64 * DT).sin()], DT);
        }
        let want = (hz / fc).atan() / (std::f64::consts::TAU * hz);
        // The continuous one-pole's delay; the sampled one adds about dt/2.
        let got = f.measured_lag_s();
        assert!((got - want).abs() < 0.6 * DT, "measured {got} vs group delay {want}");
    }

    /// White noise on a still hand: the output variance is the one-pole's
    /// `α / (2 − α)` of the input's (statistics, 20 000 samples).
    #[test]
    fn still_hands_noise_shrinks_as_the_one_pole_predicts() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let cfg = JitterConfig { min_cutoff_hz: 1.0, ..JitterConfig::OFF };
        let mut f = JitterFilter::<1>::new(cfg);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let sigma = 0.006;
        let n = 20_000;
        let mut sum2 = 0.0;
        for k in 0..n {
            let z: f64 = StandardNormal.sample(&mut rng);
            let y = f.step(&[sigma * z], DT);
            if k > 500 {
                sum2 += y[0] * y[0];
            }
        }
        let var = sum2 / (n - 501) as f64;
        let a = alpha(1.0, DT);
        let want = sigma * sigma * a / (2.0 - a);
        assert!((var / want - 1.0).abs() < 0.15, "variance {var:e} vs {want:e}");
    }

    /// Eleven encoders with 6 mrad of white noise, still for 4 s and then a
    /// ramp of 0.5 rad/s on all of them: the filter's mean cutoff (Hz) over
    /// the still hand's last 2 s and over the ramp's second half-second.
    fn still_and_ramp_cutoffs(cfg: JitterConfig) -> (f64, f64) {
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let mut f = JitterFilter::<11>::new(cfg);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (mut still, mut moving) = (0.0, 0.0);
        for k in 0..600 {
            let ramp = if k >= 400 { 0.5 * (k - 400) as f64 * DT } else { 0.0 };
            let x: [f64; 11] = std::array::from_fn(|_| {
                let z: f64 = StandardNormal.sample(&mut rng);
                ramp + 0.006 * z
            });
            f.step(&x, DT);
            if (200..400).contains(&k) {
                still += f.cutoff_hz() / 200.0;
            }
            if k >= 500 {
                moving += f.cutoff_hz() / 100.0;
            }
        }
        (still, moving)
    }

    /// Eleven still encoders with 6 mrad of white noise, then a ramp of
    /// 0.5 rad/s on all of them. Without a speed floor the noise alone
    /// reads as speed and holds the cutoff over 3 Hz, not its 1 Hz; with
    /// one, the still hand's cutoff is at least 1 Hz lower (3.7 → 2.1 Hz
    /// here: the floor sits at the low end of the noise's speed, which
    /// wanders above it), and the ramp still opens the filter, to at least
    /// three quarters of the cutoff it gets without the floor.
    #[test]
    fn the_speed_floor_keeps_noise_from_opening_the_filter() {
        // The filter the floor was added to: the rate at 1 Hz, no margin.
        let run = |rise: f64| {
            still_and_ramp_cutoffs(JitterConfig {
                speed_floor_rise: rise,
                speed_cutoff_hz: 1.0,
                speed_floor_margin: 0.0,
                ..JitterConfig::TELEOPD
            })
        };
        let (still_plain, moving_plain) = run(0.0);
        let (still_floor, moving_floor) = run(0.05);
        assert!(still_plain > 3.0, "without a floor the noise held the cutoff at {still_plain:.2} Hz");
        assert!(still_floor < still_plain - 1.0, "with the floor {still_floor:.2} Hz, without {still_plain:.2} Hz");
        assert!(
            moving_floor > 0.75 * moving_plain,
            "ramp: {moving_floor:.1} Hz with the floor, {moving_plain:.1} without"
        );
    }

    /// The same still noisy encoders and ramp with the rate low-passed at
    /// 3 Hz (the daemon's): its faster rate reads the noise's excursions
    /// above the floor, and the margin above the floor keeps them from
    /// opening a still hand's filter (3.6 → 1.1 Hz here, within 0.5 Hz of
    /// the 1 Hz it gets with no noise at all), while the ramp still opens it
    /// to at least four fifths of its cutoff without the margin (the margin
    /// is twice the floor's speed off the ramp's).
    #[test]
    fn the_margin_above_the_floor_keeps_a_faster_rate_from_reading_noise_as_motion() {
        let run =
            |margin: f64| still_and_ramp_cutoffs(JitterConfig { speed_floor_margin: margin, ..JitterConfig::TELEOPD });
        assert_eq!(JitterConfig::TELEOPD.speed_cutoff_hz, 3.0);
        let (still_plain, moving_plain) = run(0.0);
        let (still_margin, moving_margin) = run(JitterConfig::TELEOPD.speed_floor_margin);
        eprintln!("still {still_plain:.2} -> {still_margin:.2} Hz, ramp {moving_plain:.1} -> {moving_margin:.1} Hz");
        assert!(still_plain > 2.0, "without the margin the noise held the cutoff at {still_plain:.2} Hz");
        assert!(still_margin < 1.5, "with the margin a still hand's cutoff is {still_margin:.2} Hz");
        assert!(
            moving_margin > 0.8 * moving_plain,
            "ramp: {moving_margin:.1} Hz with the margin, {moving_plain:.1} without"
        );
    }

    /// A turn from rest on noiseless encoders: the rate's low-pass sets how
    /// soon the cutoff rises, so 100 ms into a 0.5 rad/s ramp the output
    /// trails the input by at most four fifths as much with the rate at
    /// 3 Hz as at 1 Hz (the 1€ filter's usual; 1.0 against 1.9 mrad here).
    #[test]
    fn a_faster_rate_opens_the_filter_sooner_at_a_turns_onset() {
        let shortfall = |speed_cutoff_hz: f64| {
            let cfg = JitterConfig { speed_cutoff_hz, ..JitterConfig::TELEOPD };
            let mut f = JitterFilter::<11>::new(cfg);
            let mut y = [0.0; 11];
            for k in 0..=110 {
                let x = if k >= 100 { 0.5 * (k - 100) as f64 * DT } else { 0.0 };
                y = f.step(&[x; 11], DT);
            }
            0.5 * 10.0 * DT - y[0]
        };
        let (slow, fast) = (shortfall(1.0), shortfall(3.0));
        eprintln!("shortfall 100 ms into the ramp: {slow:.4} rad at 1 Hz, {fast:.4} rad at 3 Hz");
        assert!(fast < 0.8 * slow, "{fast:.4} rad at 3 Hz, {slow:.4} rad at 1 Hz");
    }

    /// Eleven encoders with 6 mrad of white noise from the first sample:
    /// the rate starts at zero and takes its settling to reach the noise's
    /// speed, so a floor taken at its start sat below the noise and read it
    /// as motion (the cutoff 2.8 Hz over the first tenth of a second, not
    /// 1 Hz).
    /// Followed up while the rate settles, the floor keeps a still hand's
    /// filter shut from the start: its mean cutoff over the first second,
    /// and over every tenth of it, within 0.5 Hz of the still 1 Hz.
    #[test]
    fn a_still_hands_filter_is_shut_from_its_first_sample() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let mut f = JitterFilter::<11>::new(JitterConfig::TELEOPD);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut tenths = [0.0; 10];
        for k in 0..100 {
            let x: [f64; 11] = std::array::from_fn(|_| {
                let z: f64 = StandardNormal.sample(&mut rng);
                0.006 * z
            });
            f.step(&x, DT);
            tenths[k / 10] += f.cutoff_hz() / 10.0;
        }
        let mean = tenths.iter().sum::<f64>() / 10.0;
        let worst = tenths.iter().cloned().fold(0.0, f64::max);
        eprintln!("cutoff over the first second's tenths: {tenths:.2?} Hz");
        assert!(mean < 1.5 && worst < 1.5, "cutoff over the first second: mean {mean:.2} Hz, tenths {tenths:.2?}");
    }

    /// While the hand is still the output settles from the first (noisy)
    /// sample for `settle_s`; a motion ends the settling at once (here
    /// within 60 ms of a 0.5 rad/s ramp's onset, 0.3 s in), and a reset
    /// starts it again. A still hand settles for exactly `settle_s`.
    #[test]
    fn the_settling_lasts_while_the_hand_is_still_and_ends_at_its_first_motion() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let cfg = JitterConfig::TELEOPD;
        assert_eq!(cfg.settle_s, 0.5);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let mut noisy = |ramp: f64| -> [f64; 11] {
            std::array::from_fn(|_| {
                let z: f64 = StandardNormal.sample(&mut rng);
                ramp + 0.006 * z
            })
        };
        let mut f = JitterFilter::<11>::new(cfg);
        let mut ended = None;
        for k in 0..60 {
            let ramp = if k >= 30 { 0.5 * (k - 30) as f64 * DT } else { 0.0 };
            f.step(&noisy(ramp), DT);
            if k == 29 {
                assert!(f.settling(), "still, 0.3 s in: settling");
            }
            if ended.is_none() && !f.settling() {
                ended = Some(k);
            }
        }
        let ended = ended.expect("the ramp ends the settling");
        assert!((30..=36).contains(&ended), "settling ended at sample {ended}, the ramp began at 30");
        f.reset();
        let mut still_until = 0;
        for k in 0..100 {
            f.step(&noisy(0.0), DT);
            if f.settling() {
                still_until = k;
            }
        }
        // The first sample is at 0 s; the 50th step is 0.5 s after it.
        assert_eq!(still_until, 49, "a still hand settles for settle_s");
        let mut off = JitterFilter::<11>::new(JitterConfig::OFF);
        off.step(&noisy(0.0), DT);
        assert!(!off.settling(), "off: never settling");
    }

    #[test]
    fn off_passes_samples_through() {
        let mut f = JitterFilter::<3>::new(JitterConfig::OFF);
        assert_eq!(f.step(&[1.0, 2.0, 3.0], DT), [1.0, 2.0, 3.0]);
        assert_eq!(f.step(&[4.0, 5.0, 6.0], DT), [4.0, 5.0, 6.0]);
        assert_eq!(f.lag_s(DT), 0.0);
    }
}
