//! The operator's view, closed at the robot: how late the robot's object
//! trails the operator's intent, measured online by the slave, and the
//! extra reach along the predicted trajectory that takes that lag to zero.
//!
//! [`super::ResponseLag`] measures the robot's own lag behind the goal it is
//! given. What the operator sees is the lag behind what they did, which
//! also holds the predictor's own phase error: a predictor trained on mean
//! squared error under-reaches (it hedges toward the present), so a goal
//! taken the intent's delay plus the robot's lag ahead still trails. Only
//! what the robot site receives and measures is used: each intent's
//! estimated θ at its glove sample's stamp (shared clock) and the measured
//! object, never the operator's truth.

use std::collections::VecDeque;

use nalgebra::Vector3;

use super::response_lag::{SETTLE_NS, axes_to_fit, stepped};

/// Step of the coarse lag search (ns).
const COARSE_NS: i64 = 5_000_000;

/// The trim's bound either way unless [`TrackingTrim::bounded`] sets one
/// (ns; `slave.lag_trim_max_ms`'s default).
pub const DEFAULT_MAX_TRIM_NS: f64 = 200e6;

/// A measured object, with the reach its goal was taken at beyond the
/// intent's delay (the trim and the robot's own lag beside it).
#[derive(Clone, Copy, Debug)]
struct Measured {
    rotation: Vector3<f64>,
    reach_ns: Vector3<f64>,
}

/// Online estimate, per axis `a` of the rotation vector, of the lag `T_a`
/// in `object_a(t) ≈ θ_a(t − T_a)` (θ: the operator's estimated intent as
/// the intents carry it, at their glove stamps), and the trim it drives.
///
/// Both series are kept for `window_ns` (`slave.lag_trim_window_ms`). A
/// window must hold more than one turn and its stop: over a single slow
/// ramp, a lag and an offset between object and intent read the same, and
/// fits over 1 s of a slow operator's turns scattered from −95 to +65 ms
/// around a true lag near zero, which the integrator summed into 80 ms of
/// extra reach (docs/fidelity-notes.md). Every `refit_ns`, once the
/// objects span half of it, for each axis
/// whose intent moved at least `min_motion` in the window (and a quarter
/// of the most any axis moved), the lag from
/// `min_lag_ns` (a lead) to `max_lag_ns` with the least variance of
/// `object_a(t) − θ_a(t − T)` (θ interpolated; coarse 5 ms, then 1 ms) is
/// found; if it is inside the range (a best lag at its end is not
/// identified) and that variance is at most `max_unexplained` of the object's,
/// the axis's trim moves `gain` of the way to the trim that would have
/// cancelled it: the reach the window's objects were measured under, on
/// average (the trim and the robot's own lag beside it, `beside_ns`), plus
/// `T_a`, less the robot's lag now (kept within ±`max_trim_ns`).
///
/// A lag measured over a window belongs to the reaches in force then.
/// Added to the trim now (an integrator), each refit of much the same
/// window counted it again, and the trim cycled (over 3 s windows, 19-64 ms
/// around a robot's 40 ms). The robot's lag is measured behind the goal,
/// which the trim takes further ahead, so it grows with the trim (with the
/// goal's rate; with the present's, it is measured behind the present). Left out
/// of the window's reach, it was counted twice, and the daemon on MuJoCo
/// took its goal 257 ms ahead after 10 s; counted in, 87-115 ms over 20 s
/// (85-95 ms without the trim). With a predictor that
/// under-reaches, a further reach cancels less than its own length, and the
/// trim approaches its fixed point in steps. A step of the intent (a new
/// grasp) forgets both series, as [`super::ResponseLag`] does.
#[derive(Clone, Debug)]
pub struct TrackingTrim {
    intents: VecDeque<(u64, Vector3<f64>)>,
    objects: VecDeque<(u64, Measured)>,
    window_ns: u64,
    refit_ns: u64,
    min_lag_ns: i64,
    max_lag_ns: i64,
    min_motion: f64,
    max_unexplained: f64,
    gain: f64,
    max_trim_ns: f64,
    last_fit_ns: u64,
    /// No object is taken before this (ns): the hand's slew after a step.
    settle_until_ns: u64,
    trim_ns: Vector3<f64>,
    lag_ns: Vector3<f64>,
    fits: [u64; 3],
}

impl TrackingTrim {
    /// A trim starting at zero that moves `gain` of the way toward the one
    /// each lag measured over the last `window_ns` calls for (0: measure
    /// only, never trim).
    pub fn new(gain: f64, window_ns: u64) -> Self {
        Self {
            intents: VecDeque::with_capacity(512),
            objects: VecDeque::with_capacity(512),
            window_ns,
            refit_ns: 250_000_000,
            min_lag_ns: -100_000_000,
            max_lag_ns: 200_000_000,
            min_motion: 0.02,
            max_unexplained: 0.25,
            gain,
            max_trim_ns: DEFAULT_MAX_TRIM_NS,
            last_fit_ns: 0,
            settle_until_ns: 0,
            trim_ns: Vector3::zeros(),
            lag_ns: Vector3::zeros(),
            fits: [0; 3],
        }
    }

    /// The trim bounded to ±`max_ns` (`slave.lag_trim_max_ms`; 200 ms
    /// unless set). A lag that no further reach cancels (on MuJoCo, the
    /// 55 mm cube about z trailed by 20-28 ms whatever the reach) is the
    /// windup of an integrator whose actuator has saturated: at the default
    /// 200 ms bound, the trim took the goal up to 276 ms ahead over the
    /// daemon's 48 s.
    pub fn bounded(mut self, max_ns: f64) -> Self {
        self.max_trim_ns = max_ns.max(0.0);
        self
    }

    /// Sets the trim (tests of what the slave does with one).
    #[cfg(test)]
    pub(super) fn set_trim_ns(&mut self, trim_ns: Vector3<f64>) {
        self.trim_ns = trim_ns;
    }

    /// The extra reach per axis (ns; negative: less far ahead).
    pub fn trim_ns(&self) -> Vector3<f64> {
        self.trim_ns
    }

    /// The last measured lag of the object behind the operator's intent,
    /// per axis (ns; negative: the object leads; 0 until fitted).
    pub fn lag_ns(&self) -> Vector3<f64> {
        self.lag_ns
    }

    /// Fits so far, over all axes.
    pub fn fits(&self) -> u64 {
        self.fits.iter().sum()
    }

    /// Forgets the samples (a new grasp), keeping the trim.
    pub fn clear(&mut self) {
        self.intents.clear();
        self.objects.clear();
    }

    /// An intent's estimated θ at its glove stamp. A step of the intent (a
    /// new grasp starts it from zero again) forgets both series, and no
    /// object is taken for the hand's slew back after it.
    pub fn push_intent(&mut self, stamp_ns: u64, theta: Vector3<f64>) {
        let Some(&(t, last)) = self.intents.back() else {
            self.intents.push_back((stamp_ns, theta));
            return;
        };
        if t >= stamp_ns {
            return;
        }
        if stepped(t, &last, stamp_ns, &theta) {
            self.clear();
            self.settle_until_ns = stamp_ns + SETTLE_NS;
        }
        push_bounded(&mut self.intents, (stamp_ns, theta), self.window_ns);
    }

    /// The measured object at `t_ns`, its goal reached `beside_ns` ahead
    /// besides the trim (the robot's own lag, per axis); refits when due.
    pub fn push_object(&mut self, t_ns: u64, rotation: Vector3<f64>, beside_ns: Vector3<f64>) {
        if t_ns < self.settle_until_ns || self.objects.back().is_some_and(|s| s.0 >= t_ns) {
            return;
        }
        push_bounded(
            &mut self.objects,
            (t_ns, Measured { rotation, reach_ns: beside_ns + self.trim_ns }),
            self.window_ns,
        );
        // Over a short span the intent is nearly a ramp, whose lag cannot be
        // told from an offset: fit once half the window is there.
        let span = t_ns - self.objects.front().map_or(t_ns, |s| s.0);
        if t_ns < self.last_fit_ns + self.refit_ns || 2 * span < self.window_ns {
            return;
        }
        self.last_fit_ns = t_ns;
        let moving = axes_to_fit(self.intents.iter().map(|s| &s.1), self.min_motion);
        let under = self.objects.iter().map(|s| s.1.reach_ns).sum::<Vector3<f64>>() / self.objects.len() as f64;
        for a in (0..3).filter(|&a| moving[a]) {
            if let Some(lag) = self.fit(a) {
                self.lag_ns[a] = lag;
                let target = (under[a] + lag - beside_ns[a]).clamp(-self.max_trim_ns, self.max_trim_ns);
                self.trim_ns[a] += self.gain * (target - self.trim_ns[a]);
                self.fits[a] += 1;
            }
        }
    }

    fn fit(&self, axis: usize) -> Option<f64> {
        let coarse = (self.min_lag_ns / COARSE_NS..=self.max_lag_ns / COARSE_NS).map(|k| k * COARSE_NS);
        let (best, ..) = self.best_of(axis, coarse)?;
        let fine = (best - COARSE_NS..=best + COARSE_NS)
            .step_by(1_000_000)
            .filter(|l| (self.min_lag_ns..=self.max_lag_ns).contains(l));
        let (lag, unexplained) = self.best_of(axis, fine)?;
        // A best lag at an end of the range is no minimum: not identified.
        let inside = lag - COARSE_NS >= self.min_lag_ns && lag + COARSE_NS <= self.max_lag_ns;
        (inside && unexplained <= self.max_unexplained).then_some(lag as f64)
    }

    /// The lag among `lags` (ns) with the least variance of
    /// `object_a(t) − θ_a(t − lag)` over the object samples whose `t − lag`
    /// the intents span (at least 20), with that variance as a share of
    /// the object's own over the same samples.
    ///
    /// (Choosing the lag of the greatest correlation instead, which forgives
    /// an object that turns too far, led the object by 15-20 ms in the
    /// closed loop with constant velocity, whose far reach overshoots.)
    fn best_of(&self, axis: usize, lags: impl Iterator<Item = i64>) -> Option<(i64, f64)> {
        let (first, last) = (self.intents.front()?.0 as i64, self.intents.back()?.0 as i64);
        let mut best: Option<(i64, f64, f64)> = None;
        for lag in lags {
            let (mut n, mut sd, mut sdd, mut so, mut soo) = (0usize, 0.0, 0.0, 0.0, 0.0);
            let mut i = 0;
            for &(t, Measured { rotation: o, .. }) in &self.objects {
                let at = t as i64 - lag;
                if at < first || at > last {
                    continue;
                }
                while i + 1 < self.intents.len() && (self.intents[i + 1].0 as i64) < at {
                    i += 1;
                }
                let (t0, g0) = self.intents[i];
                let Some(&(t1, g1)) = self.intents.get(i + 1) else { continue };
                let f = (at - t0 as i64) as f64 / (t1 - t0) as f64;
                let d = o[axis] - (g0[axis] + (g1[axis] - g0[axis]) * f.clamp(0.0, 1.0));
                n += 1;
                sd += d;
                sdd += d * d;
                so += o[axis];
                soo += o[axis] * o[axis];
            }
            if n < 20 {
                continue;
            }
            let nf = n as f64;
            let var = sdd / nf - (sd / nf).powi(2);
            let object_var = soo / nf - (so / nf).powi(2);
            if best.is_none_or(|b| var < b.1) {
                best = Some((lag, var, object_var));
            }
        }
        best.map(|(lag, var, object_var)| (lag, if object_var > 0.0 { var / object_var } else { f64::INFINITY }))
    }
}

fn push_bounded<T>(q: &mut VecDeque<(u64, T)>, s: (u64, T), window_ns: u64) {
    while q.front().is_some_and(|f| f.0 + window_ns < s.0) {
        q.pop_front();
    }
    q.push_back(s);
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: u64 = 1_000_000;

    /// An object that trails the intent by 30 ms about x and leads it by
    /// 10 ms about z is measured so on the first fit; the trim then moves by
    /// the gain's share of each.
    #[test]
    fn measures_the_lag_behind_the_intent_per_axis() {
        let mut r = TrackingTrim::new(0.3, 1_000 * MS);
        let theta = |t: f64| Vector3::new(0.3 * (2.0 * t).sin(), 0.0, 0.2 * (3.0 * t).cos());
        // intents at their glove stamps every 10 ms; objects at 1 kHz.
        let mut first_fit = None;
        for ms in 0..1300u64 {
            let t = ms as f64 * 1e-3;
            if ms % 10 == 0 {
                r.push_intent(1_000 * MS + ms * MS, theta(t));
            }
            let object = Vector3::new(theta(t - 0.030).x, 0.0, theta(t + 0.010).z);
            r.push_object(1_000 * MS + ms * MS, object, Vector3::zeros());
            if first_fit.is_none() && r.fits() > 0 {
                first_fit = Some((r.lag_ns(), r.trim_ns()));
            }
        }
        let (lag, trim) = first_fit.expect("fitted");
        assert!((lag.x - 30e6).abs() < 1.5e6 && (lag.z + 10e6).abs() < 1.5e6, "{lag}");
        assert_eq!(lag.y, 0.0, "y never moved");
        assert!((trim - 0.3 * lag).norm() < 1.0, "{trim}");
    }

    /// Closed around a robot that trails its goal by 40 ms behind a goal
    /// that reaches the trim ahead of the intent, the trim settles at 40 ms
    /// and the object's lag behind the intent goes to zero.
    #[test]
    fn the_trim_settles_where_the_object_no_longer_trails() {
        let mut r = TrackingTrim::new(0.3, 1_000 * MS);
        let theta = |t: f64| 0.4 * (1.3 * t).sin() + 0.1 * (3.1 * t).sin();
        for ms in 0..8000u64 {
            let t = ms as f64 * 1e-3;
            if ms % 10 == 0 {
                r.push_intent(1_000 * MS + ms * MS, Vector3::new(0.0, theta(t), 0.0));
            }
            // the goal (a perfect predictor's sample trim ahead), followed 40 ms late
            let reach = r.trim_ns().y * 1e-9;
            r.push_object(1_000 * MS + ms * MS, Vector3::new(0.0, theta(t - 0.040 + reach), 0.0), Vector3::zeros());
        }
        assert!((r.trim_ns().y - 40e6).abs() < 3e6, "{}", r.trim_ns());
        assert!(r.lag_ns().y.abs() < 3e6, "{}", r.lag_ns());
    }

    /// An intent that does not move tells nothing, and an object that does
    /// not follow the intent (noise) is not fitted: the trim stays zero.
    #[test]
    fn no_motion_or_no_relation_keeps_the_trim() {
        let mut r = TrackingTrim::new(0.3, 1_000 * MS);
        let noise = |k: u64| ((k.wrapping_mul(2654435761) % 1000) as f64 / 1000.0 - 0.5) * 0.04;
        for ms in 0..3000u64 {
            if ms % 10 == 0 {
                r.push_intent(1_000 * MS + ms * MS, Vector3::new(0.1, noise(ms), 0.0));
            }
            r.push_object(
                1_000 * MS + ms * MS,
                Vector3::new(0.1, 0.03 * (ms as f64 * 7e-4).sin(), 0.0),
                Vector3::zeros(),
            );
        }
        assert_eq!(r.trim_ns(), Vector3::zeros());
        assert_eq!(r.fits(), 0);
    }

    /// Feeds 3 s: intents every 10 ms at their glove stamps, objects at
    /// 1 kHz, each a function of time (s).
    fn feed(r: &mut TrackingTrim, intent: impl Fn(f64) -> Vector3<f64>, object: impl Fn(f64) -> Vector3<f64>) {
        for ms in 0..3000u64 {
            let t = ms as f64 * 1e-3;
            if ms % 10 == 0 {
                r.push_intent(1_000 * MS + ms * MS, intent(t));
            }
            r.push_object(1_000 * MS + ms * MS, object(t), Vector3::zeros());
        }
    }

    /// The operator turns about x; y carries the grasp's leakage (5 % of
    /// x, past `min_motion`), which the object shows 150 ms late. Only x
    /// is fitted: leakage the main motion drives has no lag of its own.
    #[test]
    fn an_axis_that_only_leaks_is_not_fitted() {
        let mut r = TrackingTrim::new(0.3, 1_000 * MS);
        let x = |t: f64| 0.3 * (2.0 * t).sin();
        feed(
            &mut r,
            |t| Vector3::new(x(t), 0.05 * x(t), 0.0),
            |t| Vector3::new(x(t - 0.030), 0.05 * x(t - 0.150), 0.0),
        );
        assert!((r.lag_ns().x - 30e6).abs() < 1.5e6, "{}", r.lag_ns());
        assert_eq!((r.lag_ns().y, r.trim_ns().y), (0.0, 0.0));
    }

    /// An object 350 ms behind the intent, past the 200 ms the search
    /// covers: the best lag in the range is at its end, which is no
    /// measurement, and the trim stays zero rather than run to its limit.
    #[test]
    fn a_lag_past_the_range_is_not_measured() {
        let mut r = TrackingTrim::new(0.3, 1_000 * MS);
        let x = |t: f64| 0.3 * (2.0 * t).sin();
        feed(&mut r, |t| Vector3::new(x(t), 0.0, 0.0), |t| Vector3::new(x(t - 0.350), 0.0, 0.0));
        assert_eq!((r.fits(), r.trim_ns().x), (0, 0.0));
    }

    /// A slow operator: turns of 0.25 rad over 1.5 s, each held 1 s, and
    /// an object 40 ms behind its goal with 1 mrad of sensor noise, closed
    /// as in the test above. Over a 1 s window most fits see one ramp, on
    /// which a lag reads as an offset, and the noise picks the lag; over
    /// the default 3 s each fit holds a stop, and the trim settles at the
    /// robot's 40 ms.
    #[test]
    fn a_window_over_a_turn_and_its_stop_measures_a_slow_operator() {
        let turn = |t: f64| {
            let phase = t.rem_euclid(5.0);
            let ramp = |u: f64| 0.25 * (u / 1.5).clamp(0.0, 1.0);
            if phase < 2.5 { ramp(phase) } else { 0.25 - ramp(phase - 2.5) }
        };
        let noise = |k: u64| ((k.wrapping_mul(2654435761) % 1000) as f64 / 1000.0 - 0.5) * 2e-3;
        let settle = |window_ns: u64| {
            let mut r = TrackingTrim::new(0.3, window_ns);
            let mut trims = Vec::new();
            for ms in 0..20_000u64 {
                let t = ms as f64 * 1e-3;
                if ms % 10 == 0 {
                    r.push_intent(1_000 * MS + ms * MS, Vector3::new(0.0, turn(t), 0.0));
                }
                let reach = r.trim_ns().y * 1e-9;
                r.push_object(
                    1_000 * MS + ms * MS,
                    Vector3::new(0.0, turn(t - 0.040 + reach) + noise(ms), 0.0),
                    Vector3::zeros(),
                );
                if ms >= 10_000 && ms % 250 == 0 {
                    trims.push(r.trim_ns().y * 1e-6);
                }
            }
            trims.iter().map(|trim| (trim - 40.0).abs()).fold(0.0, f64::max)
        };
        let (one, three) = (settle(1_000 * MS), settle(3_000 * MS));
        assert!(three < 3.0, "3 s window: the trim strays {three:.1} ms from 40 ms");
        assert!(one > 2.0 * three, "1 s window: {one:.1} ms against {three:.1} ms");
    }

    /// The robot's own lag beside the trim is counted once: the reach is
    /// their sum, and when the robot's lag is refitted from 0 to 30 ms
    /// (after the trim settled at a robot's 40 ms), the trim gives up as
    /// much within a second (half the way at each refit), instead of
    /// keeping the reach 30 ms past it until the window has forgotten.
    #[test]
    fn the_robots_own_lag_beside_the_trim_is_counted_once() {
        let mut r = TrackingTrim::new(0.5, 3_000 * MS);
        let theta = |t: f64| 0.4 * (1.3 * t).sin() + 0.1 * (3.1 * t).sin();
        let mut worst = 0.0f64;
        for ms in 0..16_000u64 {
            let t = ms as f64 * 1e-3;
            if ms % 10 == 0 {
                r.push_intent(1_000 * MS + ms * MS, Vector3::new(0.0, theta(t), 0.0));
            }
            let beside = if ms < 10_000 { 0.0 } else { 30e6 };
            let reach = (beside + r.trim_ns().y) * 1e-9;
            r.push_object(
                1_000 * MS + ms * MS,
                Vector3::new(0.0, theta(t - 0.040 + reach), 0.0),
                Vector3::new(0.0, beside, 0.0),
            );
            if (9_000..10_000).contains(&ms) || ms >= 11_000 {
                worst = worst.max((reach * 1e3 - 40.0).abs());
            }
        }
        assert!(worst < 6.0, "the reach strayed {worst:.1} ms from 40 ms");
        assert!((r.trim_ns().y - 10e6).abs() < 2e6, "{}", r.trim_ns());
    }

    /// An object that trails the intent by 25 ms whatever the reach (a
    /// hand that cannot turn it sooner): the trim rises to its bound and
    /// stays there, where at the default bound it climbs on past 150 ms.
    #[test]
    fn a_lag_no_reach_cancels_stops_the_trim_at_its_bound() {
        let run = |max_ns: f64| {
            let mut r = TrackingTrim::new(0.5, 3_000 * MS).bounded(max_ns);
            let theta = |t: f64| 0.4 * (1.3 * t).sin() + 0.1 * (3.1 * t).sin();
            let mut highest = 0.0f64;
            for ms in 0..30_000u64 {
                let t = ms as f64 * 1e-3;
                if ms % 10 == 0 {
                    r.push_intent(1_000 * MS + ms * MS, Vector3::new(0.0, 0.0, theta(t)));
                }
                r.push_object(1_000 * MS + ms * MS, Vector3::new(0.0, 0.0, theta(t - 0.025)), Vector3::zeros());
                highest = highest.max(r.trim_ns().z);
            }
            (highest * 1e-6, r.trim_ns().z * 1e-6)
        };
        let (highest, end) = run(50e6);
        assert!(highest <= 50.0 + 1e-9 && end > 45.0, "bounded: highest {highest:.1} ms, at the end {end:.1} ms");
        let (_, at_default) = run(200e6);
        assert!(at_default > 150.0, "at the default bound: {at_default:.1} ms");
    }

    /// A new grasp starts the intent from zero again: the step forgets
    /// both series, and the hand's slew back (here 150 ms late, no lag of
    /// the robot's) is not fitted; the fits after it measure the robot's
    /// 30 ms again.
    #[test]
    fn a_new_grasp_forgets_the_window() {
        let mut r = TrackingTrim::new(0.0, 3_000 * MS);
        let theta = |t: f64| if t < 5.0 { 0.3 + 0.3 * (2.0 * t).sin() } else { 0.3 * (2.0 * (t - 5.0)).sin() };
        let mut lags = Vec::new();
        for ms in 0..9_000u64 {
            let t = ms as f64 * 1e-3;
            if ms % 10 == 0 {
                r.push_intent(1_000 * MS + ms * MS, Vector3::new(theta(t), 0.0, 0.0));
            }
            // The hand slews back over 150 ms after the step, then follows 30 ms late.
            let object =
                if (5.0..5.15).contains(&t) { theta(4.97) * (1.0 - (t - 5.0) / 0.15) } else { theta(t - 0.030) };
            let fits = r.fits();
            r.push_object(1_000 * MS + ms * MS, Vector3::new(object, 0.0, 0.0), Vector3::zeros());
            if r.fits() > fits && t > 5.0 {
                lags.push(r.lag_ns().x * 1e-6);
            }
        }
        assert!(!lags.is_empty());
        assert!(lags.iter().all(|l| (l - 30.0).abs() < 2.0), "{lags:?}");
    }
}
