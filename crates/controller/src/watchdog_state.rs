//! The watchdog's states.

/// What the watchdog lets the controller do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WatchdogState {
    /// No goal received yet: hold the reference pose.
    WaitingForGoal,
    /// The goal is fresh: track it.
    Tracking,
    /// The goal is stale: hold the last `q_des`, ease the grip.
    Holding,
}
