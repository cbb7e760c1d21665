//! Detects reordering as it is observed at delivery (private).

use std::collections::VecDeque;

/// Slots are numbered in enqueue order; `done[i]` says whether slot
/// `low + i` has been delivered. A delivery is reordered when an earlier
/// slot (at least `low`) is still in flight.
#[derive(Debug, Clone, Default)]
pub(crate) struct OrderTracker {
    low: u64,
    done: VecDeque<bool>,
}

impl OrderTracker {
    pub(crate) fn with_capacity(n: usize) -> Self {
        OrderTracker { low: 0, done: VecDeque::with_capacity(n) }
    }

    /// Allocates the next slot number.
    #[inline]
    pub(crate) fn enqueue(&mut self) -> u64 {
        self.done.push_back(false);
        self.low + self.done.len() as u64 - 1
    }

    /// Marks `seq` delivered; returns whether an earlier slot is in flight.
    #[inline]
    pub(crate) fn deliver(&mut self, seq: u64) -> bool {
        let i = (seq - self.low) as usize;
        self.done[i] = true;
        let reordered = i > 0;
        while self.done.front() == Some(&true) {
            self.done.pop_front();
            self.low += 1;
        }
        reordered
    }
}
