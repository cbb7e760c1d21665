//! The messages stages exchange, as one type, and a stage's outbox.

use telehand_msgs::{GloveSample, HandCommand, HandState, HapticFeedback, Intent};

/// One message of the pipeline's streams.
#[derive(Clone, Copy, Debug)]
#[allow(clippy::large_enum_variant)] // copied at most a few thousand times a second, never boxed
pub enum Msg {
    /// A glove sample (`GLOVE`).
    Glove(GloveSample),
    /// An intent (`INTENT_TX`, `INTENT_RX`).
    Intent(Intent),
    /// A command to the hand (`HAND_COMMAND`).
    Command(HandCommand),
    /// A hand state (`HAND_STATE_TX`, `HAND_STATE_RX`, `PLANT_STATE`).
    HandState(HandState),
    /// Haptic feedback for the glove (`FEEDBACK`).
    Feedback(HapticFeedback),
}

impl Msg {
    /// The glove sample, if it is one.
    pub fn as_glove(&self) -> Option<&GloveSample> {
        if let Msg::Glove(m) = self { Some(m) } else { None }
    }

    /// The intent, if it is one.
    pub fn as_intent(&self) -> Option<&Intent> {
        if let Msg::Intent(m) = self { Some(m) } else { None }
    }

    /// The command, if it is one.
    pub fn as_command(&self) -> Option<&HandCommand> {
        if let Msg::Command(m) = self { Some(m) } else { None }
    }

    /// The hand state, if it is one.
    pub fn as_hand_state(&self) -> Option<&HandState> {
        if let Msg::HandState(m) = self { Some(m) } else { None }
    }

    /// The feedback, if it is one.
    pub fn as_feedback(&self) -> Option<&HapticFeedback> {
        if let Msg::Feedback(m) = self { Some(m) } else { None }
    }

    /// The stamp of the sample it derives from (ns).
    pub fn stamp_ns(&self) -> u64 {
        match self {
            Msg::Glove(m) => m.header.stamp_ns,
            Msg::Intent(m) => m.header.stamp_ns,
            Msg::Command(m) => m.header.stamp_ns,
            Msg::HandState(m) => m.header.stamp_ns,
            Msg::Feedback(m) => m.header.stamp_ns,
        }
    }
}

/// What a stage sends in one tick: (service, message), in sending order.
/// Reused tick after tick, so sending allocates nothing once warm.
#[derive(Debug, Default)]
pub struct Outbox {
    items: Vec<(&'static str, Msg)>,
}

impl Outbox {
    /// Queues `msg` on `service`.
    pub fn push(&mut self, service: &'static str, msg: Msg) {
        self.items.push((service, msg));
    }

    /// What is queued, in order.
    pub fn items(&self) -> &[(&'static str, Msg)] {
        &self.items
    }

    /// Whether nothing is queued.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Empties it.
    pub fn clear(&mut self) {
        self.items.clear();
    }
}
