//! The daemon's monotonic clock and fixed-rate loops with deadline counting.
//!
//! Every process on one host reads the same CLOCK_MONOTONIC, so a stamp taken
//! in the master is comparable with the slave's clock: the latencies the
//! stages report are differences of such stamps.

use std::time::Duration;

/// Nanoseconds of CLOCK_MONOTONIC.
pub fn now_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes into the timespec we own; CLOCK_MONOTONIC
    // is always available on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// A loop at a fixed period on the monotonic clock. Each tick has a deadline
/// (its start plus one period); a tick that begins after its deadline counts
/// as a miss, and the schedule skips ahead rather than bursting to catch up.
#[derive(Debug)]
pub struct RateLoop {
    period_ns: u64,
    next_ns: u64,
    /// Ticks so far.
    pub ticks: u64,
    /// Ticks that began after their deadline.
    pub misses: u64,
}

impl RateLoop {
    /// A loop at `rate_hz` starting now on the monotonic clock.
    pub fn new(rate_hz: f64) -> Self {
        Self::starting_at(rate_hz, now_ns())
    }

    /// A loop at `rate_hz` whose first tick is at `start_ns` on whatever
    /// clock the caller passes to [`take_tick`](Self::take_tick) (the
    /// monotonic one or a simulated one).
    pub fn starting_at(rate_hz: f64, start_ns: u64) -> Self {
        let period_ns = (1e9 / rate_hz).round().max(1.0) as u64;
        Self { period_ns, next_ns: start_ns, ticks: 0, misses: 0 }
    }

    /// The period (ns).
    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// The next tick's scheduled time (ns).
    pub fn next_ns(&self) -> u64 {
        self.next_ns
    }

    /// If the next tick is due at `now`, counts it (and skips any missed
    /// ones, counting one miss) and returns its scheduled time. Reads no
    /// clock.
    pub fn take_tick(&mut self, now: u64) -> Option<u64> {
        if now < self.next_ns {
            return None;
        }
        if now > self.next_ns + self.period_ns {
            self.misses += 1;
            // Skip the missed ticks.
            let behind = (now - self.next_ns) / self.period_ns;
            self.next_ns += behind * self.period_ns;
        }
        let tick = self.next_ns;
        self.next_ns += self.period_ns;
        self.ticks += 1;
        Some(tick)
    }

    /// For a source that samples on its own clock (the synthetic glove):
    /// the earliest tick due at `now` not yet taken, one per call, so a
    /// late caller gets every overdue tick in order, each counted a miss
    /// if it is taken after its deadline. More than `max_behind` ticks
    /// behind, the schedule skips ahead as [`take_tick`](Self::take_tick)
    /// does. Reads no clock.
    pub fn take_due(&mut self, now: u64, max_behind: u64) -> Option<u64> {
        if now < self.next_ns {
            return None;
        }
        if (now - self.next_ns) / self.period_ns >= max_behind.max(1) {
            return self.take_tick(now);
        }
        let tick = self.next_ns;
        if now > tick + self.period_ns {
            self.misses += 1;
        }
        self.next_ns += self.period_ns;
        self.ticks += 1;
        Some(tick)
    }

    /// Sleeps until the next tick on the monotonic clock and returns its
    /// scheduled time.
    pub fn wait(&mut self) -> u64 {
        let now = now_ns();
        if now < self.next_ns {
            std::thread::sleep(Duration::from_nanos(self.next_ns - now));
        }
        self.take_tick(now_ns().max(self.next_ns)).expect("due")
    }
}

/// Streaming percentiles over a bounded window of recent values (the live
/// figures), kept in a ring buffer; `percentile` sorts a scratch copy.
#[derive(Debug, Clone)]
pub struct Window {
    values: Vec<f64>,
    scratch: Vec<f64>,
    next: usize,
    filled: bool,
}

impl Window {
    /// A window of the last `capacity` values.
    pub fn new(capacity: usize) -> Self {
        Self { values: vec![0.0; capacity], scratch: Vec::with_capacity(capacity), next: 0, filled: false }
    }

    /// Adds a value.
    pub fn push(&mut self, v: f64) {
        self.values[self.next] = v;
        self.next = (self.next + 1) % self.values.len();
        if self.next == 0 {
            self.filled = true;
        }
    }

    /// How many values it holds.
    pub fn len(&self) -> usize {
        if self.filled { self.values.len() } else { self.next }
    }

    /// Whether it holds nothing.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The p-th percentile (0..=100) by nearest rank; NaN when empty.
    pub fn percentile(&mut self, p: f64) -> f64 {
        let n = self.len();
        if n == 0 {
            return f64::NAN;
        }
        self.scratch.clear();
        self.scratch.extend_from_slice(&self.values[..n]);
        self.scratch.sort_by(|a, b| a.total_cmp(b));
        let rank = ((p / 100.0) * n as f64).ceil().max(1.0) as usize;
        self.scratch[rank.min(n) - 1]
    }

    /// Root mean square; NaN when empty.
    pub fn rms(&self) -> f64 {
        let n = self.len();
        if n == 0 {
            return f64::NAN;
        }
        (self.values[..n].iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt()
    }
}

/// Asks the kernel for timers as precise as it can give this process
/// (`PR_SET_TIMERSLACK` of 1 ns instead of the default 50 µs), so a loop's
/// sleep ends on its deadline rather than up to 50 µs after it.
pub fn precise_timers() {
    #[cfg(target_os = "linux")]
    // SAFETY: prctl(PR_SET_TIMERSLACK) takes a plain integer and changes only this thread's slack.
    unsafe {
        libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_percentiles() {
        let mut w = Window::new(100);
        assert!(w.percentile(50.0).is_nan());
        for i in 1..=100 {
            w.push(i as f64);
        }
        assert_eq!(w.percentile(50.0), 50.0);
        assert_eq!(w.percentile(99.0), 99.0);
        assert_eq!(w.percentile(100.0), 100.0);
        w.push(1000.0); // overwrites 1
        assert_eq!(w.len(), 100);
        assert_eq!(w.percentile(100.0), 1000.0);
    }

    #[test]
    fn a_late_tick_skips_ahead_and_a_late_source_catches_up() {
        let mut skip = RateLoop::starting_at(100.0, 0);
        assert_eq!(skip.take_tick(0), Some(0));
        assert_eq!(skip.take_tick(5_000_000), None);
        // 35 ms late: one miss, the missed ticks skipped
        assert_eq!(skip.take_tick(45_000_000), Some(40_000_000));
        assert_eq!((skip.ticks, skip.misses, skip.next_ns()), (2, 1, 50_000_000));
        let mut due = RateLoop::starting_at(100.0, 0);
        assert_eq!(due.take_due(0, 8), Some(0));
        let got: Vec<u64> = std::iter::from_fn(|| due.take_due(45_000_000, 8)).collect();
        assert_eq!(got, [10_000_000, 20_000_000, 30_000_000, 40_000_000]);
        // taken at 45 ms, 10, 20 and 30 ms began after their deadlines (one period later)
        assert_eq!((due.ticks, due.misses), (5, 3));
        // beyond max_behind it skips
        assert_eq!(due.take_due(1_000_000_000, 8), Some(1_000_000_000));
        assert_eq!(due.misses, 4);
    }

    #[test]
    fn monotonic() {
        let a = now_ns();
        let b = now_ns();
        assert!(b >= a);
    }
}
