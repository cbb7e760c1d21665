//! The slave as a [`Stage`]: the plant's tick around [`SlaveStage`], and
//! which ticks send their command.

use anyhow::Result;
use telehand_msgs::{StageStats, services};

use super::{Msg, Outbox, Role, Stage};
use crate::clock::RateLoop;
use crate::config::SlaveConfig;
use crate::pipeline::SlaveStage;

/// Which plant ticks send their command to the hand: `impedance_hz` a
/// second on average, for any ratio to `plant_hz` (every third tick at
/// 1000 / 333.3 Hz, alternately every second and third at 1000 / 400 Hz),
/// counted on the slave's command numbers, so a run on the monotonic
/// clock and one on a simulated clock send the same commands.
#[derive(Clone, Copy, Debug)]
pub struct CommandDecimation {
    /// Commands per plant tick, at most 1.
    ratio: f64,
}

impl CommandDecimation {
    /// For a plant ticking at `plant_hz` and an impedance loop at
    /// `impedance_hz` (both > 0; an impedance rate above the plant's sends
    /// every tick).
    pub fn new(plant_hz: f64, impedance_hz: f64) -> Self {
        Self { ratio: (impedance_hz / plant_hz).clamp(0.0, 1.0) }
    }

    /// Whether the command numbered `seq` (the `seq`-th plant tick, from 0)
    /// goes out: the first, and each that starts a new impedance period.
    pub fn sends(&self, seq: u64) -> bool {
        seq == 0 || (seq as f64 * self.ratio).floor() > ((seq - 1) as f64 * self.ratio).floor()
    }
}

/// Intents (`INTENT_RX`) applied the moment they arrive, an external
/// plant's measured states (`PLANT_STATE`) kept as they arrive; on every
/// plant tick the controller (and the Rust plant) steps, the command goes
/// out when [`CommandDecimation`] says (`HAND_COMMAND`) and the hand state
/// when due (`HAND_STATE_TX`).
pub struct SlaveTask {
    slave: SlaveStage,
    plant: RateLoop,
    commands: CommandDecimation,
}

impl SlaveTask {
    /// The slave for its section of the configuration (`[slave]`), its
    /// first plant tick at `start_ns`.
    pub fn new(config: &SlaveConfig, start_ns: u64) -> Result<Self> {
        Ok(Self {
            slave: SlaveStage::new(config)?,
            plant: RateLoop::starting_at(config.plant_hz, start_ns),
            commands: CommandDecimation::new(config.plant_hz, config.impedance_hz),
        })
    }

    /// The stage's logic and figures.
    pub fn slave(&self) -> &SlaveStage {
        &self.slave
    }

    /// The same, mutable.
    pub fn slave_mut(&mut self) -> &mut SlaveStage {
        &mut self.slave
    }
}

impl Stage for SlaveTask {
    fn role(&self) -> Role {
        Role::Slave
    }

    fn on_input(&mut self, service: &'static str, msg: &Msg, at: u64) {
        match (service, msg) {
            // Applied at once, so its latency is the hops', not the plant period's.
            (services::INTENT_RX, Msg::Intent(i)) => {
                self.slave.on_intent(i, at);
            }
            (services::PLANT_STATE, Msg::HandState(s)) => {
                self.slave.on_plant_state(s, at);
            }
            _ => {}
        }
    }

    fn next_deadline(&self) -> Option<u64> {
        Some(self.plant.next_ns())
    }

    fn tick(&mut self, now: u64, out: &mut Outbox) -> Result<bool> {
        if self.plant.take_tick(now).is_none() {
            return Ok(false);
        }
        let (command, state) = self.slave.tick(now)?;
        if self.commands.sends(command.header.seq) {
            out.push(services::HAND_COMMAND, Msg::Command(command));
        }
        if let Some(s) = state {
            out.push(services::HAND_STATE_TX, Msg::HandState(s));
        }
        Ok(true)
    }

    fn fill_stats(&mut self, s: &mut StageStats) {
        let v = &mut self.slave;
        (s.iterations, s.deadline_misses) = (self.plant.ticks, self.plant.misses);
        s.latency_p50_ms = v.latency_ms.percentile(50.0);
        s.latency_p99_ms = v.latency_ms.percentile(99.0);
        s.error_rms_rad = v.goal_error.rms();
        s.rejected = v.rejected + v.plant_rejected;
        s.response_lag_ms = v.response_lag.lag_ns() * 1e-6;
        s.goal_lookahead_ms = v.goal_lookahead_ns() as f64 * 1e-6;
        if let Some((joint, rad)) = v.start_blocked {
            s.start_blocked_joint = joint as u32 + 1;
            s.start_blocked_rad = rad;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Over one second of plant ticks, `impedance_hz` commands, evenly
    /// spread (gaps of floor and ceil of the ratio), for ratios that are
    /// and are not whole numbers.
    #[test]
    fn the_command_rate_is_the_impedance_rate_for_any_ratio() {
        for (plant, imp) in [(1000.0, 333.0), (1000.0, 250.0), (1000.0, 400.0), (1000.0, 1000.0), (2000.0, 700.0)] {
            let d = CommandDecimation::new(plant, imp);
            let sent: Vec<u64> = (0..plant as u64).filter(|&n| d.sends(n)).collect();
            assert_eq!(sent.len() as f64, imp, "{plant} / {imp} Hz");
            let ratio = plant / imp;
            for w in sent.windows(2) {
                let gap = (w[1] - w[0]) as f64;
                assert!(gap == ratio.floor() || gap == ratio.ceil(), "{plant} / {imp} Hz: a gap of {gap} ticks");
            }
        }
        // faster than the plant: every tick
        assert!((0..100).all(|n| CommandDecimation::new(1000.0, 2000.0).sends(n)));
    }
}
