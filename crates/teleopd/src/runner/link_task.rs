//! The link as a [`Stage`]: both directions of the channel model, due
//! whenever a frame is.

use anyhow::Result;
use telehand_msgs::{HandState, Intent, StageStats, services};

use super::{Msg, Outbox, Role, Stage};
use crate::pipeline::LinkStage;

/// Intents `INTENT_TX` → `INTENT_RX`, hand states `HAND_STATE_TX` →
/// `HAND_STATE_RX`, through [`LinkStage`]'s two channels. A message is
/// pushed when it arrives; the stage is due when the channel model's next
/// delivery is (at once on an ideal link), so it needs no tick of its own.
pub struct LinkTask {
    link: LinkStage,
    intents: Vec<Intent>,
    states: Vec<HandState>,
}

impl LinkTask {
    /// The link running `link`.
    pub fn new(link: LinkStage) -> Self {
        Self { link, intents: Vec::with_capacity(64), states: Vec::with_capacity(64) }
    }

    /// The stage's logic and figures.
    pub fn link(&self) -> &LinkStage {
        &self.link
    }

    /// The same, mutable.
    pub fn link_mut(&mut self) -> &mut LinkStage {
        &mut self.link
    }
}

impl Stage for LinkTask {
    fn role(&self) -> Role {
        Role::Link
    }

    fn on_input(&mut self, service: &'static str, msg: &Msg, at: u64) {
        match (service, msg) {
            (services::INTENT_TX, Msg::Intent(i)) => self.link.push_intent(*i, at),
            (services::HAND_STATE_TX, Msg::HandState(s)) => self.link.push_state(*s, at),
            _ => {}
        }
    }

    fn next_deadline(&self) -> Option<u64> {
        self.link.next_delivery()
    }

    fn tick(&mut self, now: u64, out: &mut Outbox) -> Result<bool> {
        let (intents, states) = (&mut self.intents, &mut self.states);
        self.link.pop(now, |i| intents.push(i), |s| states.push(s));
        let delivered = !intents.is_empty() || !states.is_empty();
        for i in intents.drain(..) {
            out.push(services::INTENT_RX, Msg::Intent(i));
        }
        for s in states.drain(..) {
            out.push(services::HAND_STATE_RX, Msg::HandState(s));
        }
        Ok(delivered)
    }

    fn fill_stats(&mut self, s: &mut StageStats) {
        s.latency_p50_ms = self.link.intent_delay_ms.percentile(50.0);
        s.latency_p99_ms = self.link.intent_delay_ms.percentile(99.0);
        s.rejected = self.link.corrupted_dropped;
    }
}
