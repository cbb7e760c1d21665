//! Counts of accepted and rejected samples.

/// What [`crate::IntentEstimator::step`] did with the samples it was given.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RejectCounts {
    /// Samples accepted (including those that re-anchored).
    pub accepted: u64,
    /// Rejected: a NaN or infinite encoder.
    pub non_finite: u64,
    /// Rejected: an encoder outside its range plus the margin.
    pub out_of_range: u64,
    /// Rejected: a time stamp not after the last accepted one.
    pub time_not_increasing: u64,
    /// Accepted after a gap longer than `max_gap_s`: the sample
    /// re-anchored the differencing, nothing was integrated across the gap.
    pub gaps: u64,
}

impl RejectCounts {
    /// All rejected samples.
    pub fn rejected(&self) -> u64 {
        self.non_finite + self.out_of_range + self.time_not_increasing
    }
}
