//! The glove-source trait.

use telehand_msgs::GloveSample;

use crate::Result;

/// Anything that yields timestamped 11-encoder glove samples: the synthetic
/// [`crate::Operator`], [`crate::McapReplay`] and [`crate::UdpGloveBridge`].
///
/// `Ok(None)` means "no sample now". For finite sources (operator, replay)
/// it also means the source is exhausted and [`GloveSource::is_exhausted`]
/// turns true; a live source (UDP) may yield more later. Sources never
/// read a clock: the time stamp comes from the sample.
pub trait GloveSource {
    /// The next sample, if one is available.
    fn next_sample(&mut self) -> Result<Option<GloveSample>>;

    /// The next sample available at `now_ns`, the receiver's monotonic
    /// time, handed in by the caller. A live source whose sender stamps on
    /// its own clock maps the stamps onto the receiver's and drops samples
    /// that arrive too late ([`crate::UdpGloveBridge`]); the default ignores
    /// the time.
    fn next_sample_at(&mut self, now_ns: u64) -> Result<Option<GloveSample>> {
        let _ = now_ns;
        self.next_sample()
    }

    /// Whether the source will never yield another sample.
    fn is_exhausted(&self) -> bool {
        false
    }

    /// A descriptor that turns readable when a live source may have a
    /// sample (its socket), for a caller that waits on several at once;
    /// `None` for the others.
    fn readable_fd(&self) -> Option<std::os::fd::RawFd> {
        None
    }

    /// Inputs a live source dropped so far, by reason (none for the others).
    fn drops(&self) -> SourceDrops {
        SourceDrops::default()
    }
}

/// Inputs a live glove source dropped, by reason; none of them reached the
/// caller.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SourceDrops {
    /// Could not be read (length, magic, version, checksum, count,
    /// non-finite values, unknown names).
    pub malformed: u64,
    /// Arrived too late to be of use.
    pub stale: u64,
    /// Not newer than the last one taken (duplicated, replayed, reordered).
    pub out_of_order: u64,
}
