//! The rate at which the slave's goal actually moves, measured from the
//! goals it applies: the least-squares slope of the goal over a short
//! window.
//!
//! Along a predicted trajectory that is not the trajectory's own slope. The
//! goal is the latest intent's prediction at the sample its delay calls
//! for, and each intent revises the prediction: at the start of a turn the
//! predictor has not seen it coming, so the trajectory's slope is small
//! while every new intent moves the goal on; at a stop the trajectory still
//! runs on while every new intent pulls the goal back. Fed forward, the
//! slope lags both, and the error feedback makes up the rest late.
//! Measured on the goals themselves, the rate follows the revisions within
//! the window.

use std::collections::VecDeque;

use nalgebra::Vector3;

/// A goal that jumps further than this between two samples (rad, on any
/// axis) has stepped: a new grasp starts the operator's intent from zero
/// again, or the link came back after a gap. The window forgets what came
/// before, so the step is not fed forward as a rate. (An intent's revision
/// of the prediction moves the goal by hundredths of a radian.)
const GOAL_STEP_RAD: f64 = 0.1;

/// Least-squares slope, per axis, of the goal over the last `window_ns`.
#[derive(Clone, Debug)]
pub struct GoalRate {
    samples: VecDeque<(u64, Vector3<f64>)>,
    window_ns: u64,
}

impl GoalRate {
    /// Over `window_ns` (0: [`GoalRate::rate`] is always `None`).
    pub fn new(window_ns: u64) -> Self {
        Self { samples: VecDeque::new(), window_ns }
    }

    /// The goal `theta` (rotation vector, rad) at `now` (ns, increasing).
    pub fn push(&mut self, now: u64, theta: Vector3<f64>) {
        if self.window_ns == 0 {
            return;
        }
        if let Some(&(t, last)) = self.samples.back() {
            if now <= t {
                return;
            }
            if (theta - last).amax() > GOAL_STEP_RAD {
                self.samples.clear();
            }
        }
        self.samples.push_back((now, theta));
        while self.samples.front().is_some_and(|&(t, _)| t + self.window_ns < now) {
            self.samples.pop_front();
        }
    }

    /// The slope (rad/s per axis), once the samples span half the window.
    pub fn rate(&self) -> Option<Vector3<f64>> {
        let (&(first, _), &(last, _)) = (self.samples.front()?, self.samples.back()?);
        if 2 * (last - first) < self.window_ns {
            return None;
        }
        let n = self.samples.len() as f64;
        let tm = self.samples.iter().map(|&(t, _)| (t - first) as f64 * 1e-9).sum::<f64>() / n;
        let ym = self.samples.iter().map(|&(_, y)| y).sum::<Vector3<f64>>() / n;
        let (mut sxy, mut sxx) = (Vector3::zeros(), 0.0);
        for &(t, y) in &self.samples {
            let x = (t - first) as f64 * 1e-9 - tm;
            sxy += (y - ym) * x;
            sxx += x * x;
        }
        (sxx > 0.0).then(|| sxy / sxx)
    }

    /// Forgets every sample.
    pub fn reset(&mut self) {
        self.samples.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: u64 = 1_000_000;

    /// A goal that moves at ω reads ω once the window is half full,
    /// whatever its offset; a goal as a staircase (the intents of a hold
    /// predictor, 10 ms apart) reads its mean rate.
    #[test]
    fn a_ramp_reads_its_rate() {
        let omega = Vector3::new(0.5, -1.5, 2.0);
        let mut r = GoalRate::new(20 * MS);
        for k in 0..=9u64 {
            r.push(k * MS, Vector3::repeat(0.3) + omega * (k as f64 * 1e-3));
        }
        assert!(r.rate().is_none(), "under half a window: no rate");
        for k in 10..=40u64 {
            r.push(k * MS, Vector3::repeat(0.3) + omega * (k as f64 * 1e-3));
        }
        assert!((r.rate().unwrap() - omega).amax() < 1e-9, "{:?}", r.rate());
        let mut stairs = GoalRate::new(40 * MS);
        for k in 0..=400u64 {
            stairs.push(k * MS, omega * ((k / 10 * 10) as f64 * 1e-3));
        }
        assert!((stairs.rate().unwrap() - omega).amax() < 0.1 * omega.amax(), "{:?}", stairs.rate());
    }

    /// A step of the goal (a new grasp, 0.4 rad) is not a rate: the window starts
    /// again after it, and reads the ramp that follows.
    #[test]
    fn a_step_starts_the_window_again() {
        let omega = Vector3::new(0.0, 0.0, 1.0);
        let mut r = GoalRate::new(20 * MS);
        for k in 0..30u64 {
            r.push(k * MS, omega * (k as f64 * 1e-3));
        }
        r.push(30 * MS, Vector3::new(0.0, 0.0, -0.4));
        assert!(r.rate().is_none(), "right after a step: {:?}", r.rate());
        for k in 31..=45u64 {
            r.push(k * MS, Vector3::new(0.0, 0.0, -0.4) + omega * ((k - 30) as f64 * 1e-3));
        }
        assert!((r.rate().unwrap() - omega).amax() < 1e-9, "{:?}", r.rate());
    }
}
