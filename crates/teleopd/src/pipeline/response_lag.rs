//! The robot's own response lag, measured online by the slave: how long its
//! object trails the goal it is given (with the present's rate fed forward,
//! the trajectory at the present, which drives it). Only what the robot measures is used
//! (its goal and its object's rotation), never the operator's truth.

use std::collections::VecDeque;

use nalgebra::Vector3;

/// Step of the coarse lag search (ns).
const COARSE_NS: u64 = 5_000_000;

/// An axis is fitted only if its range is at least this share of the
/// largest axis's.
const MIN_SHARE_OF_MAIN: f64 = 0.25;

/// A goal that moves faster than this between two samples (rad/s, on any
/// axis) has stepped: a new grasp starts the operator's intent from zero
/// again, or the link came back after a gap. No hand follows a step as a
/// delayed copy of it (the Allegro's joints turn at 7 rad/s, its object
/// slower), so the samples around one measure the speed limit, not a lag.
const GOAL_STEP_RAD_PER_S: f64 = 10.0;

/// After a step of the goal, samples are not taken for this long (ns): the
/// hand's slew back to the goal and its settling are no lag either.
pub(super) const SETTLE_NS: u64 = 300_000_000;

/// Whether a series that was `from` at `t0` and is `to` at `t1` (ns,
/// t1 > t0) stepped: moved faster than [`GOAL_STEP_RAD_PER_S`] on any axis.
/// Shared by [`ResponseLag`] (its goal) and [`super::TrackingTrim`] (the
/// intent).
pub(super) fn stepped(t0: u64, from: &Vector3<f64>, t1: u64, to: &Vector3<f64>) -> bool {
    (to - from).amax() / ((t1 - t0) as f64 * 1e-9) > GOAL_STEP_RAD_PER_S
}

/// The axes whose series `values` moves enough to fit a lag on: a range of
/// at least `min_motion` and at least [`MIN_SHARE_OF_MAIN`] of the largest
/// axis's. An axis that hardly moves next to another (the operator turns
/// about one; the others carry the grasp's leakage, which the main motion
/// drives) says nothing about its own lag. Shared by [`ResponseLag`] and
/// [`super::TrackingTrim`].
pub(super) fn axes_to_fit<'a>(values: impl Iterator<Item = &'a Vector3<f64>>, min_motion: f64) -> [bool; 3] {
    let (lo, hi) =
        values.fold((Vector3::repeat(f64::MAX), Vector3::repeat(f64::MIN)), |(l, h), v| (l.inf(v), h.sup(v)));
    let range = (hi - lo).map(|r| r.max(0.0));
    std::array::from_fn(|a| range[a] >= min_motion && range[a] >= MIN_SHARE_OF_MAIN * range.max())
}

/// Online estimate of the lag `L_a` in `object_a(t) ≈ goal_a(t − L_a)`, per
/// axis `a` of the rotation vector: a hand turns an object faster about
/// some axes than others (fingers that must abduct are slower than
/// fingers that curl), so one lag would over-compensate the fast axes and
/// under-compensate the slow ones.
///
/// Samples (goal and object rotation vectors, at the hand-state rate) are
/// kept for `window_ns`; every `refit_ns`, once they span half of it (over
/// a shorter span a goal is nearly a ramp, whose lag cannot be told from an
/// offset; an axis's first fit, taken whole, waits for all of it: on
/// MuJoCo, half a window of an object settling into its grasp while the
/// goal began to turn read 191 ms about x, and the goal was taken 211 ms
/// ahead until later fits had halved it away), for each axis whose goal moved
/// enough in the window to tell lags apart (at least `min_motion`, and a
/// quarter of the most any axis moved), the lag from 0 to `max_lag_ns`
/// (to 1 ms, coarse to fine; the goal linearly interpolated) with the
/// smallest variance of the difference on that axis (an offset between
/// object and goal, such as a grasp that slipped, does not count) is found, and that axis's
/// estimate moves halfway toward it. An axis that has not moved keeps its
/// estimate (at first the configured guess), and so does an axis whose
/// object the lagged goal does not explain (the difference's variance at
/// the best lag above `max_unexplained` of the object's variance): an axis the
/// operator does not turn carries only the grasp's leakage and the
/// estimator's noise, whose best "lag" is anywhere in the search range.
/// A best lag at the end of the range is not a measurement either: fed
/// back, it would take the goal to the end of the predicted horizon,
/// whose far samples the robot then trails further still.
///
/// A step of the goal (faster than [`GOAL_STEP_RAD_PER_S`]: a new grasp, a
/// link back after a gap) forgets the samples, and none is taken for
/// [`SETTLE_NS`] after it: fitted across a step, the hand's slew back read
/// as a lag of 90 ms and more, on an axis the operator was no longer
/// turning, and that axis kept it until it was turned again.
#[derive(Clone, Debug)]
pub struct ResponseLag {
    samples: VecDeque<(u64, Vector3<f64>, Vector3<f64>)>,
    window_ns: u64,
    refit_ns: u64,
    max_lag_ns: u64,
    min_motion: f64,
    max_unexplained: f64,
    last_fit_ns: u64,
    /// The goal at the latest sample pushed (taken or not), to tell a step.
    last_goal: Option<(u64, Vector3<f64>)>,
    /// No sample is taken before this (ns): the settling after a step.
    settle_until_ns: u64,
    lag_ns: Vector3<f64>,
    fits: [u64; 3],
}

impl ResponseLag {
    /// An estimator starting from `initial_ns` (the configured guess).
    pub fn new(initial_ns: f64) -> Self {
        Self {
            samples: VecDeque::with_capacity(512),
            window_ns: 2_000_000_000,
            refit_ns: 250_000_000,
            max_lag_ns: 200_000_000,
            min_motion: 0.02,
            max_unexplained: 0.25,
            last_fit_ns: 0,
            last_goal: None,
            settle_until_ns: 0,
            lag_ns: Vector3::repeat(initial_ns.max(0.0)),
            fits: [0; 3],
        }
    }

    /// The current estimate per axis (ns).
    pub fn axis_lag_ns(&self) -> Vector3<f64> {
        self.lag_ns
    }

    /// The slowest measured axis's lag (ns), the figure the report and
    /// `HandState::response_lag_ns` carry; an axis that has not moved
    /// enough to be fitted does not count (the guess while none has).
    pub fn lag_ns(&self) -> f64 {
        let fitted = (0..3).filter(|&a| self.fits[a] > 0).map(|a| self.lag_ns[a]);
        fitted.reduce(f64::max).unwrap_or_else(|| self.lag_ns.max())
    }

    /// Fits so far, over all axes (0: still the initial guess).
    pub fn fits(&self) -> u64 {
        self.fits.iter().sum()
    }

    /// Forgets the samples (a new grasp), keeping the estimate.
    pub fn clear(&mut self) {
        self.samples.clear();
        self.last_goal = None;
    }

    /// One sample at `t_ns`: the goal in force and the measured object.
    pub fn push(&mut self, t_ns: u64, goal: Vector3<f64>, object: Vector3<f64>) {
        if self.last_goal.is_some_and(|(t, _)| t >= t_ns) {
            return;
        }
        if let Some((t, g)) = self.last_goal.replace((t_ns, goal))
            && stepped(t, &g, t_ns, &goal)
        {
            self.samples.clear();
            self.settle_until_ns = t_ns + SETTLE_NS;
        }
        if t_ns < self.settle_until_ns {
            return;
        }
        while self.samples.front().is_some_and(|s| s.0 + self.window_ns < t_ns) {
            self.samples.pop_front();
        }
        if self.samples.len() == self.samples.capacity() {
            self.samples.pop_front();
        }
        self.samples.push_back((t_ns, goal, object));
        // Over a short span a goal is nearly a ramp, and a ramp's lag cannot
        // be told from an offset: fit once half the window is there, and an
        // axis's first fit, which is taken whole, once all of it is.
        let span = t_ns - self.samples.front().map_or(t_ns, |s| s.0);
        if t_ns >= self.last_fit_ns + self.refit_ns && 2 * span >= self.window_ns {
            self.last_fit_ns = t_ns;
            let moving = axes_to_fit(self.samples.iter().map(|s| &s.1), self.min_motion);
            // Full: the whole window, or as much of it as the samples hold
            // (at a state rate past 256 Hz they hold less than 2 s).
            let full = span >= self.window_ns || self.samples.len() == self.samples.capacity();
            let fitted = self.fits;
            for a in (0..3).filter(|&a| moving[a] && (full || fitted[a] > 0)) {
                if let Some(l) = self.fit(a) {
                    self.lag_ns[a] = if self.fits[a] == 0 { l } else { 0.5 * (self.lag_ns[a] + l) };
                    self.fits[a] += 1;
                }
            }
        }
    }

    fn fit(&self, axis: usize) -> Option<f64> {
        // Coarse to fine: every 5 ms, then every 1 ms around the best (the
        // squared error is smooth in the lag for a hand's motion); a quarter
        // of the lags, so a fit costs the slave's loop well under a period.
        let coarse = (0..=self.max_lag_ns / COARSE_NS).map(|k| k * COARSE_NS);
        let (best, _) = self.best_of(axis, coarse)?;
        let lo = best.saturating_sub(COARSE_NS - 1_000_000);
        let fine = (0..2 * COARSE_NS / 1_000_000 - 1).map(|k| lo + k * 1_000_000).filter(|&l| l <= self.max_lag_ns);
        let (lag, mse) = self.best_of(axis, fine)?;
        // A best lag at the end of the range is no minimum: the lag is not
        // identified (the object is not following this goal).
        if lag + COARSE_NS > self.max_lag_ns {
            return None;
        }
        let n = self.samples.len() as f64;
        let mean = self.samples.iter().map(|s| s.2[axis]).sum::<f64>() / n;
        let var = self.samples.iter().map(|s| (s.2[axis] - mean).powi(2)).sum::<f64>() / n;
        (mse <= self.max_unexplained * var).then_some(lag as f64)
    }

    /// The lag among `lags` (ns) with the smallest variance of the
    /// difference `object_a(t) − goal_a(t − lag)` on `axis` (at least 20
    /// samples), if any, and that variance.
    fn best_of(&self, axis: usize, lags: impl Iterator<Item = u64>) -> Option<(u64, f64)> {
        let mut best = (f64::INFINITY, 0u64);
        let len = self.samples.len();
        for lag in lags {
            let (mut s, mut se, mut n) = (0.0, 0.0, 0usize);
            // `t − lag` grows with t: one sweep finds each bracketing pair
            // (i: the first sample later than t − lag).
            let mut i = 0;
            for &(t, _, o) in &self.samples {
                let Some(at) = t.checked_sub(lag) else { continue };
                while i < len && self.samples[i].0 <= at {
                    i += 1;
                }
                if i == 0 || i >= len {
                    continue;
                }
                let (t0, g0, _) = self.samples[i - 1];
                let (t1, g1, _) = self.samples[i];
                let g = g0[axis] + (g1[axis] - g0[axis]) * ((at - t0) as f64 / (t1 - t0) as f64);
                s += o[axis] - g;
                se += (o[axis] - g).powi(2);
                n += 1;
            }
            let var = se / n as f64 - (s / n as f64).powi(2);
            if n >= 20 && var < best.0 {
                best = (var, lag);
            }
        }
        best.0.is_finite().then_some((best.1, best.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An object that follows the goal 37 ms late is measured at 37 ms
    /// (within the 1 ms grid and the interpolation), from any guess.
    #[test]
    fn measures_a_known_delay() {
        let mut r = ResponseLag::new(120e6);
        let goal = |t: f64| Vector3::new(0.3 * (2.0 * t).sin(), 0.0, 0.1 * t.cos());
        for k in 0..400u64 {
            let t = k as f64 * 0.01;
            r.push(1_000_000_000 + k * 10_000_000, goal(t), goal(t - 0.037));
        }
        assert!(r.fits() > 5);
        assert!((r.lag_ns() - 37e6).abs() < 2e6, "{}", r.lag_ns());
    }

    /// An object that follows about x 60 ms late and about z 10 ms late is
    /// measured per axis; y, which never moves, keeps the guess.
    #[test]
    fn measures_each_axis_on_its_own() {
        let mut r = ResponseLag::new(25e6);
        let goal = |t: f64| Vector3::new(0.3 * (2.0 * t).sin(), 0.0, 0.2 * (3.0 * t).cos());
        for k in 0..400u64 {
            let t = k as f64 * 0.01;
            let object = Vector3::new(goal(t - 0.060).x, 0.0, goal(t - 0.010).z);
            r.push(1_000_000_000 + k * 10_000_000, goal(t), object);
        }
        let l = r.axis_lag_ns();
        assert!((l.x - 60e6).abs() < 2e6 && (l.z - 10e6).abs() < 2e6 && l.y == 25e6, "{l}");
        assert_eq!(r.lag_ns(), l.x);
    }

    /// An axis whose goal moves but whose object does not follow it (the
    /// operator turns about x; y carries the estimator's noise and the
    /// object's leakage, unrelated to it) keeps the guess, while x is
    /// measured.
    #[test]
    fn an_axis_the_goal_does_not_drive_keeps_the_guess() {
        let mut r = ResponseLag::new(25e6);
        // deterministic pseudo-noise, ±0.02 rad on the goal's y and an
        // unrelated slow drift of 0.03 rad on the object's y
        let noise = |k: u64| ((k.wrapping_mul(2654435761) % 1000) as f64 / 1000.0 - 0.5) * 0.04;
        let goal = |t: f64, k: u64| Vector3::new(0.3 * (2.0 * t).sin(), noise(k), 0.0);
        for k in 0..400u64 {
            let t = k as f64 * 0.01;
            let object = Vector3::new(goal(t - 0.030, k).x, 0.03 * (0.7 * t).sin(), 0.0);
            r.push(1_000_000_000 + k * 10_000_000, goal(t, k), object);
        }
        let l = r.axis_lag_ns();
        assert!((l.x - 30e6).abs() < 2e6, "{l}");
        assert_eq!(l.y, 25e6, "{l}");
        assert_eq!(r.lag_ns(), l.x);
    }

    /// An object held 0.1 rad off its goal (a grasp that slipped) that
    /// follows the goal 40 ms late is measured at 40 ms: the offset is not
    /// unexplained motion.
    #[test]
    fn an_offset_between_object_and_goal_does_not_hide_the_lag() {
        let mut r = ResponseLag::new(20e6);
        let goal = |t: f64| Vector3::new(0.0, 0.0, 0.15 * (1.5 * t).sin());
        for k in 0..400u64 {
            let t = k as f64 * 0.01;
            r.push(1_000_000_000 + k * 10_000_000, goal(t), goal(t - 0.040) + Vector3::new(0.0, 0.0, 0.1));
        }
        assert!((r.axis_lag_ns().z - 40e6).abs() < 2e6, "{}", r.axis_lag_ns());
    }

    /// A goal that does not move tells nothing: the guess stays.
    #[test]
    fn a_still_goal_keeps_the_guess() {
        let mut r = ResponseLag::new(50e6);
        for k in 0..300u64 {
            r.push(k * 10_000_000, Vector3::new(0.1, 0.0, 0.0), Vector3::new(0.1, 0.0, 0.0));
        }
        assert_eq!((r.fits(), r.lag_ns()), (0, 50e6));
    }

    /// The goal turns about x; its y carries leakage (5 % of x, past
    /// `min_motion`) that the object shows 150 ms late. Only x is fitted;
    /// y keeps the guess.
    #[test]
    fn an_axis_that_only_leaks_keeps_the_guess() {
        let mut r = ResponseLag::new(20e6);
        let x = |t: f64| 0.3 * (2.0 * t).sin();
        for k in 0..400u64 {
            let t = k as f64 * 0.01;
            r.push(
                1_000_000_000 + k * 10_000_000,
                Vector3::new(x(t), 0.05 * x(t), 0.0),
                Vector3::new(x(t - 0.03), 0.05 * x(t - 0.15), 0.0),
            );
        }
        let l = r.axis_lag_ns();
        assert!((l.x - 30e6).abs() < 2e6, "{l}");
        assert_eq!(l.y, 20e6, "{l}");
    }

    /// The operator turns about x, then starts again from zero about y (a
    /// new grasp: the goal's x steps back 0.3 rad at once). The hand
    /// follows 15 ms late, but no faster than 3 rad/s, so its x slews back
    /// over 100 ms. That slew is no lag: x keeps its 15 ms through the y
    /// task, and y is measured at its own 10 ms.
    #[test]
    fn a_step_of_the_goal_is_not_read_as_lag() {
        let mut r = ResponseLag::new(20e6);
        let turn = |t: f64| 0.3 * (2.0 * t).sin();
        let step_at = 4.0;
        let goal = |t: f64| {
            if t < step_at { Vector3::new(0.3 + turn(t), 0.0, 0.0) } else { Vector3::new(0.0, turn(t - step_at), 0.0) }
        };
        let mut object = Vector3::<f64>::zeros();
        for k in 0..900u64 {
            let t = k as f64 * 0.01;
            let x = goal(t - 0.015).x;
            object.x += (x - object.x).clamp(-0.03, 0.03);
            object.y = goal(t - 0.010).y;
            r.push(1_000_000_000 + k * 10_000_000, goal(t), object);
        }
        let l = r.axis_lag_ns();
        assert!((l.x - 15e6).abs() < 2e6 && (l.y - 10e6).abs() < 2e6, "{l}");
        assert!((r.lag_ns() - 15e6).abs() < 2e6, "{}", r.lag_ns());
    }

    /// An object 350 ms behind its goal, past the 200 ms searched: the best
    /// lag in range is at its end, no measurement; the guess stays.
    #[test]
    fn a_lag_past_the_range_keeps_the_guess() {
        let mut r = ResponseLag::new(20e6);
        let x = |t: f64| 0.3 * (2.0 * t).sin();
        for k in 0..400u64 {
            let t = 5.0 + k as f64 * 0.01;
            r.push(1_000_000_000 + k * 10_000_000, Vector3::new(x(t), 0.0, 0.0), Vector3::new(x(t - 0.35), 0.0, 0.0));
        }
        assert_eq!((r.fits(), r.lag_ns()), (0, 20e6));
    }

    /// The object settles into its grasp (slipping back 15 mrad/s) while
    /// the goal starts to turn slowly, then follows the goal's turns 30 ms
    /// late. Half a window of the settling alone reads a lag near 170 ms
    /// (the slip, fitted as a slowly accelerating goal seen late); the
    /// first fit waits for a whole window, and every estimate from it on
    /// is within 5 ms of 30 ms.
    #[test]
    fn the_first_fit_waits_for_a_whole_window() {
        let mut r = ResponseLag::new(20e6);
        let start = 0.95;
        let goal = |t: f64| {
            let z = if t < start { 0.05 * t * t } else { 0.05 * start * start + 0.2 * (2.5 * (t - start)).sin() };
            Vector3::new(0.0, 0.0, z)
        };
        let mut estimates = Vec::new();
        for k in 0..400u64 {
            let t = k as f64 * 0.01;
            let slip = -0.015 * t.min(start);
            r.push(1_000_000_000 + k * 10_000_000, goal(t), goal(t - 0.030) + Vector3::new(0.0, 0.0, slip));
            if r.fits() > estimates.len() as u64 {
                estimates.push(r.axis_lag_ns().z * 1e-6);
            }
        }
        assert!(estimates.len() > 3, "{estimates:?}");
        assert!(estimates.iter().all(|l| (l - 30.0).abs() < 5.0), "{estimates:?}");
    }

    /// At a 500 Hz state rate the samples hold about 1 s, less than the
    /// window: that much counts as whole for the first fit.
    #[test]
    fn a_state_rate_past_the_samples_room_still_fits() {
        let mut r = ResponseLag::new(20e6);
        let goal = |t: f64| Vector3::new(0.3 * (2.0 * t).sin(), 0.0, 0.0);
        for k in 0..2000u64 {
            let t = k as f64 * 0.002;
            r.push(1_000_000_000 + k * 2_000_000, goal(t), goal(t - 0.030));
        }
        assert!(r.fits() > 0 && (r.axis_lag_ns().x - 30e6).abs() < 2e6, "{} fits, {}", r.fits(), r.axis_lag_ns());
    }
}
