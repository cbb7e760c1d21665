//! One recorded episode of the synthetic operator.

use telehand_msgs::GloveSample;

use crate::{Axis, Split};

/// One episode: an operator rotating an object about an axis.
#[derive(Clone, Debug)]
pub struct Sequence {
    /// Split it belongs to.
    pub split: Split,
    /// Operator index in the roster.
    pub operator: usize,
    /// Object index in [`crate::ObjectSpec::catalogue`].
    pub object: usize,
    /// Rotation axis.
    pub axis: Axis,
    /// Repeat number.
    pub repeat: usize,
    /// The samples.
    pub samples: Vec<GloveSample>,
}

impl Sequence {
    /// The encoders as rows.
    pub fn encoders(&self) -> Vec<[f64; 11]> {
        self.samples.iter().map(|s| s.encoders).collect()
    }
}
