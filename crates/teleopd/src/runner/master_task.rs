//! The master as a [`Stage`]: the glove's schedule around
//! [`MasterStage`], and the haptic feedback it renders.

use anyhow::Result;
use telehand_msgs::{StageStats, services};

use super::{Msg, Outbox, Role, Stage};
use crate::clock::RateLoop;
use crate::config::MasterConfig;
use crate::pipeline::{FeedbackRenderer, GloveInput, MasterStage};

/// Glove periods a synthetic or recorded glove catches up after a stall
/// (each sample stamped at its own period); further behind, it skips.
const MAX_GLOVE_PERIODS_BEHIND: u64 = 32;

/// Glove source → estimator → predictor, at the glove rate:
/// - a synthetic or recorded glove samples on its own clock: one sample
///   per glove period, stamped at the period's scheduled time, so a late
///   tick takes every sample due since (in order), and a run on the
///   monotonic clock sees the same samples as one on a simulated clock;
/// - a live glove (ROS 2, UDP) is read at every glove tick and whenever its
///   descriptor is readable, every queued sample in order.
///
/// Out: per sample, the intent (`INTENT_TX`) first, then the sample
/// (`GLOVE`); the haptic feedback (`FEEDBACK`) on its own grid
/// (`master.feedback_rate_hz`), after a glove period's intents when both
/// are due.
pub struct MasterTask {
    master: MasterStage,
    feedback: FeedbackRenderer,
    glove: RateLoop,
    live: bool,
    readable: bool,
    finished: bool,
}

impl MasterTask {
    /// The master for its section of the configuration (`[master]`) and
    /// the run's seed (`run.seed`), reading `input`, its first glove period
    /// at `start_ns`.
    pub fn new(config: &MasterConfig, seed: u64, input: GloveInput, start_ns: u64) -> Result<Self> {
        let live = matches!(input, GloveInput::Live(_));
        Ok(Self {
            master: MasterStage::new(config, seed, input)?,
            feedback: FeedbackRenderer::new(config.feedback_rate_hz, (config.feedback_hold_ms * 1e6) as u64),
            glove: RateLoop::starting_at(config.glove_rate_hz, start_ns),
            live,
            readable: false,
            finished: false,
        })
    }

    /// The stage's logic and figures.
    pub fn master(&self) -> &MasterStage {
        &self.master
    }

    /// The same, mutable (its windows' percentiles sort in place).
    pub fn master_mut(&mut self) -> &mut MasterStage {
        &mut self.master
    }

    /// The feedback renderer's figures.
    pub fn feedback(&self) -> &FeedbackRenderer {
        &self.feedback
    }

    fn one_sample(&mut self, at: u64, out: &mut Outbox) -> Result<bool> {
        match self.master.tick(at)? {
            Some((glove, intent)) => {
                // The intent leaves first (and wakes the link); the glove
                // sample (for the recorder) can wait.
                if let Some(i) = intent {
                    out.push(services::INTENT_TX, Msg::Intent(i));
                }
                out.push(services::GLOVE, Msg::Glove(glove));
                Ok(true)
            }
            None => {
                self.finished = self.master.is_finished();
                Ok(false)
            }
        }
    }
}

impl Stage for MasterTask {
    fn role(&self) -> Role {
        Role::Master
    }

    fn on_input(&mut self, service: &'static str, msg: &Msg, at: u64) {
        if let (services::HAND_STATE_RX, Msg::HandState(s)) = (service, msg) {
            self.master.on_hand_state(s, at);
            self.feedback.on_state(s, at);
        }
    }

    fn on_readable(&mut self, _at: u64) {
        self.readable = true;
    }

    fn readable_fd(&self) -> Option<std::os::fd::RawFd> {
        self.master.input_readable_fd()
    }

    fn next_deadline(&self) -> Option<u64> {
        if self.readable {
            return Some(0);
        }
        Some(self.glove.next_ns().min(self.feedback.next_due().unwrap_or(0)))
    }

    fn tick(&mut self, now: u64, out: &mut Outbox) -> Result<bool> {
        let readable = std::mem::take(&mut self.readable);
        let ticks = self.glove.ticks;
        if self.live {
            // A live glove may have queued several samples since the last
            // tick (its clock is not ours): each goes through the
            // estimator, in order. One that has gone silent gives none,
            // and no intent leaves.
            if self.glove.take_tick(now).is_some() || readable {
                while self.one_sample(now, out)? {}
            }
        } else {
            while let Some(at) = self.glove.take_due(now, MAX_GLOVE_PERIODS_BEHIND) {
                if !self.one_sample(at, out)? {
                    break;
                }
            }
        }
        if let Some(f) = self.feedback.render(now) {
            out.push(services::FEEDBACK, Msg::Feedback(f));
        }
        Ok(self.glove.ticks > ticks || readable)
    }

    fn fill_stats(&mut self, s: &mut StageStats) {
        // The figures (sorts and sums over the windows) are computed only
        // when the statistics go out, every 100 ms, not on every tick.
        let m = &mut self.master;
        (s.iterations, s.deadline_misses) = (self.glove.ticks, self.glove.misses);
        s.error_rms_rad = m.prediction_error.rms();
        s.tracking_rms_rad = m.tracking_error.rms();
        s.lookahead = m.current_lookahead as u32;
        s.response_lag_ms = m.response_lag_ns.map_or(f64::NAN, |l| l * 1e-6);
        s.rejected = m.rejected;
        s.latency_p50_ms = m.round_trip_ms.percentile(50.0);
        s.latency_p99_ms = m.round_trip_ms.percentile(99.0);
        let f = &self.feedback;
        (s.feedback_rendered, s.feedback_zeroed, s.feedback_peak) = (f.rendered, f.zeroed, f.peak);
        let drops = m.input_drops();
        (s.input_malformed, s.input_stale, s.input_out_of_order) = (drops.malformed, drops.stale, drops.out_of_order);
    }

    fn is_finished(&self) -> bool {
        self.finished
    }
}
