//! A stage's heartbeat and statistics, every 100 ms.

use telehand_msgs::{Header, Heartbeat, StageStats};

use crate::config::Stage as Role;

/// How often a stage says it is alive and how it is doing (ns).
pub const VITALS_PERIOD_NS: u64 = 100_000_000;

/// Step times and the heartbeat's schedule of one stage; builds the
/// messages, its caller sends them (the [`Runner`](super::Runner), the
/// recorder's and the bridge's loops).
#[derive(Debug)]
pub struct Vitals {
    role: Role,
    pid: u32,
    seq: u64,
    next_ns: u64,
    step_ns_sum: f64,
    step_ns_max: f64,
    steps: u64,
}

impl Vitals {
    /// For stage `role` in process `pid`; the first heartbeat is due at once.
    pub fn new(role: Role, pid: u32) -> Self {
        Self { role, pid, seq: 0, next_ns: 0, step_ns_sum: 0.0, step_ns_max: 0.0, steps: 0 }
    }

    /// One step took `ns`.
    pub fn step_took(&mut self, ns: u64) {
        self.step_ns_sum += ns as f64;
        self.step_ns_max = self.step_ns_max.max(ns as f64);
        self.steps += 1;
    }

    /// Steps timed so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// When the next heartbeat is due (ns).
    pub fn next_ns(&self) -> u64 {
        self.next_ns
    }

    /// When due at `now` (every 100 ms): the heartbeat, and the statistics
    /// with the header, the stage, the step count and the step times
    /// filled in (`iterations` is the steps timed; a stage with a rate
    /// loop puts its own ticks and misses there).
    pub fn due(&mut self, now: u64) -> Option<(Heartbeat, StageStats)> {
        if now < self.next_ns {
            return None;
        }
        self.next_ns = now + VITALS_PERIOD_NS;
        let header = Header { seq: self.seq, stamp_ns: now };
        self.seq += 1;
        let id = self.role.id() as u32;
        let stats = StageStats {
            header,
            iterations: self.steps,
            mean_step_ns: if self.steps > 0 { self.step_ns_sum / self.steps as f64 } else { 0.0 },
            max_step_ns: self.step_ns_max,
            stage: id,
            ..StageStats::default()
        };
        Some((Heartbeat { header, stage: id, pid: self.pid }, stats))
    }
}
