//! The link stage's logic: both directions of the channel model.

use anyhow::Result;
use telehand_link_emulator::{Channel, Nanos, Profile};
use telehand_msgs::{HandState, Intent};

use super::framed::Framed;
use crate::clock::Window;

/// Intent toward the robot, hand state back, each through its own
/// seeded channel; frames that arrive corrupted are dropped and counted.
pub struct LinkStage {
    to_robot: Channel<Framed<Intent>>,
    to_operator: Channel<Framed<HandState>>,
    /// Frames dropped for a CRC mismatch.
    pub corrupted_dropped: u64,
    /// One-way delays of delivered intents (ms).
    pub intent_delay_ms: Window,
}

impl LinkStage {
    /// Channels from built-in profile names or profile files (`Profile::by_name_or_path`).
    pub fn new(to_robot: &str, to_operator: &str, seed: u64) -> Result<Self> {
        let up = Profile::by_name_or_path(to_robot).map_err(|e| anyhow::anyhow!("link.to_robot: {e}"))?;
        let down = Profile::by_name_or_path(to_operator).map_err(|e| anyhow::anyhow!("link.to_operator: {e}"))?;
        Ok(Self {
            to_robot: Channel::with_stream(&up, seed, 1).map_err(|e| anyhow::anyhow!("link.to_robot: {e}"))?,
            to_operator: Channel::with_stream(&down, seed, 2).map_err(|e| anyhow::anyhow!("link.to_operator: {e}"))?,
            corrupted_dropped: 0,
            intent_delay_ms: Window::new(1000),
        })
    }

    /// An intent leaves the master at `now`.
    pub fn push_intent(&mut self, msg: Intent, now: u64) {
        self.to_robot.push(Framed::new(msg), Nanos(now));
    }

    /// A hand state leaves the slave at `now`.
    pub fn push_state(&mut self, msg: HandState, now: u64) {
        self.to_operator.push(Framed::new(msg), Nanos(now));
    }

    /// Delivers everything due by `now`.
    pub fn pop(&mut self, now: u64, mut on_intent: impl FnMut(Intent), mut on_state: impl FnMut(HandState)) {
        let (mut bad, window) = (0, &mut self.intent_delay_ms);
        self.to_robot.pop_ready(Nanos(now), |d| match d.payload.open() {
            Some(m) => {
                window.push(d.delay().as_millis_f64());
                on_intent(m)
            }
            None => bad += 1,
        });
        self.to_operator.pop_ready(Nanos(now), |d| match d.payload.open() {
            Some(m) => on_state(m),
            None => bad += 1,
        });
        self.corrupted_dropped += bad;
    }

    /// When the next frame is due, if any is in flight.
    pub fn next_delivery(&self) -> Option<u64> {
        match (self.to_robot.next_delivery_time(), self.to_operator.next_delivery_time()) {
            (Some(a), Some(b)) => Some(a.min(b).0),
            (a, b) => a.or(b).map(|n| n.0),
        }
    }

    /// Statistics of the toward-robot channel.
    pub fn stats_to_robot(&self) -> &telehand_link_emulator::ChannelStats {
        self.to_robot.stats()
    }

    /// Statistics of the toward-operator channel.
    pub fn stats_to_operator(&self) -> &telehand_link_emulator::ChannelStats {
        self.to_operator.stats()
    }
}
