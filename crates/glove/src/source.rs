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

    /// Whether the source will never yield another sample.
    fn is_exhausted(&self) -> bool {
        false
    }
}
