use crate::Nanos;

/// The fate [`Channel::push`](crate::Channel::push) gave a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum PushOutcome {
    /// In flight; it will be ready at `delivery_time`.
    Queued {
        /// When the copy becomes ready.
        delivery_time: Nanos,
        /// When the duplicate becomes ready, if one was made and queued.
        duplicate_delivery_time: Option<Nanos>,
    },
    /// Lost by the loss model (`burst`: in Gilbert-Elliott's bad state).
    Lost {
        /// Lost in the bad state of Gilbert-Elliott.
        burst: bool,
    },
    /// Dropped: the queue was full.
    QueueFull,
}

impl PushOutcome {
    /// Whether at least one copy is in flight.
    pub fn is_queued(&self) -> bool {
        matches!(self, PushOutcome::Queued { .. })
    }
}
