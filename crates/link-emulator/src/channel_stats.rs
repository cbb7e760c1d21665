use crate::RunningStats;

/// What a channel did, counted since it was built.
///
/// `sent = lost_random + lost_burst + dropped_queue_full(originals) + in
/// flight + delivered − duplicates`; see [`Channel::in_flight`](crate::Channel::in_flight).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub struct ChannelStats {
    /// Messages pushed.
    pub sent: u64,
    /// Copies delivered (duplicates included).
    pub delivered: u64,
    /// Lost by independent/correlated random loss, or in the good state of
    /// Gilbert-Elliott.
    pub lost_random: u64,
    /// Lost in the bad state of Gilbert-Elliott.
    pub lost_burst: u64,
    /// Extra copies made by duplication.
    pub duplicated: u64,
    /// Copies delivered while a copy pushed earlier was still in flight.
    pub reordered: u64,
    /// Copies with a flipped bit.
    pub corrupted: u64,
    /// Copies dropped because `queue_limit` copies were in flight.
    pub dropped_queue_full: u64,
    /// Sampled delays below the floor `delay.min_ms`, raised to it.
    pub delay_truncated: u64,
    /// One-way delay of delivered copies (delivery − send time).
    pub delay: RunningStats,
}

impl ChannelStats {
    /// All losses (random, burst, queue full).
    pub fn lost(&self) -> u64 {
        self.lost_random + self.lost_burst + self.dropped_queue_full
    }
}
