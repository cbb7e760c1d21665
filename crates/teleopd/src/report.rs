//! The end-of-run summary: a table printed and written to report.md.

use std::fmt::Write as _;

use crate::pipeline::{LinkStage, MasterStage, SlaveStage};

/// A latency pair (ms) for a table: in µs where the larger is under 1 ms
/// (so the sub-millisecond figures keep their digits), else in ms.
pub fn p50_p99(p50_ms: f64, p99_ms: f64) -> String {
    if p99_ms < 1.0 {
        format!("{:.0} / {:.0} µs", p50_ms * 1e3, p99_ms * 1e3)
    } else {
        format!("{p50_ms:.1} / {p99_ms:.1} ms")
    }
}

/// What a run achieved.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    /// Seconds run.
    pub seconds: f64,
    /// Master: intents sent, glove samples rejected.
    pub intents_sent: u64,
    /// Glove samples or hand states rejected at the master.
    pub master_rejected: u64,
    /// RMS prediction error (rad).
    pub prediction_rms_rad: f64,
    /// RMS tracking error: robot object vs operator intent at the same instant (rad).
    pub tracking_rms_rad: f64,
    /// 99th percentile of the same (rad).
    pub tracking_p99_rad: f64,
    /// Round trip glove → hand state back, p50 / p99 (ms).
    pub round_trip_ms: (f64, f64),
    /// Lookahead used at the end (samples).
    pub lookahead: usize,
    /// Link: one-way intent delay p50 / p99 (ms).
    pub link_delay_ms: (f64, f64),
    /// Link: lost toward the robot / toward the operator.
    pub link_lost: (u64, u64),
    /// Link: frames dropped for corruption.
    pub link_corrupted: u64,
    /// Slave: intents applied / rejected.
    pub slave_applied: u64,
    /// Intents the slave rejected (stale, duplicate, non-finite).
    pub slave_rejected: u64,
    /// Intents whose goal the slave held at the grasp's reach
    /// (`slave.goal_reach_rad`).
    pub slave_held_at_reach: u64,
    /// Glove → applied latency p50 / p99 (ms).
    pub slave_latency_ms: (f64, f64),
    /// RMS object-to-goal angle at the slave (rad).
    pub goal_error_rms_rad: f64,
    /// The robot's response lag as the slave measured it (ms), and whether
    /// it was measured (false: still the configured first guess).
    pub response_lag_ms: (f64, bool),
    /// How far ahead of its intent's glove sample the slave's last goal was
    /// taken (ms): that intent's delay plus the response lag.
    pub goal_lookahead_ms: f64,
}

impl Summary {
    /// From the stages' state at the end of a run.
    pub fn from_stages(master: &mut MasterStage, link: &LinkStage, slave: &mut SlaveStage, seconds: f64) -> Self {
        let mut delay = link.intent_delay_ms.clone();
        Summary {
            seconds,
            intents_sent: link.stats_to_robot().sent,
            master_rejected: master.rejected,
            prediction_rms_rad: master.prediction_error.rms(),
            tracking_rms_rad: master.tracking_error.rms(),
            tracking_p99_rad: master.tracking_error.percentile(99.0),
            round_trip_ms: (master.round_trip_ms.percentile(50.0), master.round_trip_ms.percentile(99.0)),
            lookahead: master.current_lookahead,
            link_delay_ms: (delay.percentile(50.0), delay.percentile(99.0)),
            link_lost: (link.stats_to_robot().lost(), link.stats_to_operator().lost()),
            link_corrupted: link.corrupted_dropped,
            slave_applied: slave.applied,
            slave_rejected: slave.rejected,
            slave_held_at_reach: slave.held_at_reach,
            slave_latency_ms: (slave.latency_ms.percentile(50.0), slave.latency_ms.percentile(99.0)),
            goal_error_rms_rad: slave.goal_error.rms(),
            response_lag_ms: (slave.response_lag.lag_ns() * 1e-6, slave.response_lag.fits() > 0),
            goal_lookahead_ms: slave.goal_lookahead_ns() as f64 * 1e-6,
        }
    }

    /// A Markdown table.
    pub fn to_markdown(&self, title: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# {title}\n");
        let _ = writeln!(s, "| figure | value |\n|---|---|");
        let mut row = |k: &str, v: String| {
            let _ = writeln!(s, "| {k} | {v} |");
        };
        row("run length", format!("{:.1} s", self.seconds));
        row("intents sent", self.intents_sent.to_string());
        row("master rejected (glove samples, hand states)", self.master_rejected.to_string());
        row("lookahead at the end", format!("{} samples", self.lookahead));
        row("prediction error RMS", format!("{:.4} rad", self.prediction_rms_rad));
        row("tracking error RMS (object vs intent, same instant)", format!("{:.4} rad", self.tracking_rms_rad));
        row("tracking error p99", format!("{:.4} rad", self.tracking_p99_rad));
        row("round trip glove → hand state, p50 / p99", p50_p99(self.round_trip_ms.0, self.round_trip_ms.1));
        row("link one-way intent delay, p50 / p99", p50_p99(self.link_delay_ms.0, self.link_delay_ms.1));
        row("link lost (to robot, to operator)", format!("{} / {}", self.link_lost.0, self.link_lost.1));
        row("link frames dropped as corrupted", self.link_corrupted.to_string());
        row("slave intents applied / rejected", format!("{} / {}", self.slave_applied, self.slave_rejected));
        row("slave intents held at the grasp's reach", self.slave_held_at_reach.to_string());
        row("glove → applied latency, p50 / p99", p50_p99(self.slave_latency_ms.0, self.slave_latency_ms.1));
        row("object-to-goal error RMS (slave)", format!("{:.4} rad", self.goal_error_rms_rad));
        let (lag, measured) = self.response_lag_ms;
        row(
            "robot response lag (slave, online)",
            format!("{lag:.1} ms{}", if measured { "" } else { " (first guess, not yet measured)" }),
        );
        row("slave goal lookahead (intent delay + response lag)", format!("{:.1} ms", self.goal_lookahead_ms));
        s
    }
}
