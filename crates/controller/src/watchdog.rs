//! Goal-freshness watchdog.

use crate::error::Result;
use crate::watchdog_config::WatchdogConfig;
use crate::watchdog_state::WatchdogState;

/// Watches goal timestamps against the time passed to [`Watchdog::step`]
/// (an injected clock, seconds). Stale goal: [`WatchdogState::Holding`] and
/// the grip ramps linearly to `safe_grip`; a fresh goal: tracking resumes
/// and the grip ramps back to 1.
#[derive(Clone, Debug)]
pub struct Watchdog {
    config: WatchdogConfig,
    last_goal: Option<f64>,
    last_time: Option<f64>,
    state: WatchdogState,
    grip: f64,
}

impl Watchdog {
    /// A watchdog that has seen no goal.
    pub fn new(config: WatchdogConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self { config, last_goal: None, last_time: None, state: WatchdogState::WaitingForGoal, grip: 1.0 })
    }

    /// Records a goal stamped `stamp` (s, same clock). Older stamps than
    /// the newest seen are ignored; returns whether it was accepted.
    pub fn goal_received(&mut self, stamp: f64) -> bool {
        if !stamp.is_finite() || self.last_goal.is_some_and(|g| stamp < g) {
            return false;
        }
        self.last_goal = Some(stamp);
        true
    }

    /// Advances to `now` and returns the state.
    pub fn step(&mut self, now: f64) -> WatchdogState {
        let dt = match self.last_time {
            Some(t) if now > t => now - t,
            _ => 0.0,
        };
        self.last_time = Some(now);
        self.state = match self.last_goal {
            None => WatchdogState::WaitingForGoal,
            Some(g) if now - g > self.config.timeout => WatchdogState::Holding,
            Some(_) => WatchdogState::Tracking,
        };
        let target = if self.state == WatchdogState::Holding { self.config.safe_grip } else { 1.0 };
        let rate = if self.config.ramp_time > 0.0 {
            (1.0 - self.config.safe_grip) / self.config.ramp_time
        } else {
            f64::INFINITY
        };
        let max_step = rate * dt;
        let d = target - self.grip;
        self.grip =
            if d.abs() <= max_step || !max_step.is_finite() { target } else { self.grip + max_step * d.signum() };
        self.state
    }

    /// The state at the last step.
    pub fn state(&self) -> WatchdogState {
        self.state
    }

    /// The grip factor (1 = full minimum normal force).
    pub fn grip(&self) -> f64 {
        self.grip
    }

    /// The newest goal stamp.
    pub fn last_goal(&self) -> Option<f64> {
        self.last_goal
    }
}
