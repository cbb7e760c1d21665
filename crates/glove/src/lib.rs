//! Glove inputs for telehand: where the operator's 11 encoder readings come
//! from.
//!
//! - [`GloveSource`], the trait every source implements;
//! - [`Operator`], a synthetic operator (DESIGN.md, "The operator model"):
//!   move-and-wait rotations of a held object about x, y or z with the
//!   human profile the paper reports, eight [`OperatorProfile`]s, cubes,
//!   cylinders and spheres of 40-90 mm ([`ObjectSpec`]), encoders from an
//!   IK fit of `urdf/dexmo_glove_left.urdf` to the object's surface, noise
//!   and 12-bit quantisation, ground truth in every sample;
//! - [`McapReplay`], samples recorded by the daemon;
//! - [`UdpGloveBridge`], datagrams from a vendor SDK (`docs/glove-udp.md`);
//! - [`DatasetSpec`], the train/val/test dataset (`DATASET.md`);
//! - [`pca_explained_variance`], PCA of glove signals.
//!
//! ```
//! use telehand_glove::prelude::*;
//!
//! let task = TaskSpec::new(Axis::X).with_duration(0.5).with_rate(100.0);
//! let profile = OperatorProfile::by_name("tremor").unwrap();
//! let mut glove = Operator::new(profile, ObjectSpec::new(Shape::Cube, 0.055), task, 1)?;
//! let mut n = 0;
//! while let Some(s) = glove.next_sample()? {
//!     assert!(s.validate().is_ok());
//!     n += 1;
//! }
//! assert_eq!(n, 50);
//! assert!(glove.is_exhausted());
//! # Ok::<(), telehand_glove::GloveError>(())
//! ```
#![warn(missing_docs)]

pub mod datagram;
mod dataset;
mod error;
pub mod feedback_datagram;
mod motion;
mod object;
mod operator;
mod pca;
mod profile;
mod replay;
mod sequence;
mod source;
mod split;
mod task;
mod udp;

pub use datagram::{DATAGRAM_LEN, DatagramError, crc32, decode_datagram, encode_datagram};
pub use dataset::DatasetSpec;
pub use error::{GloveError, Result};
pub use feedback_datagram::{FEEDBACK_LEN, decode_feedback, encode_feedback};
pub use motion::MotionModel;
pub use object::{ObjectSpec, Shape};
pub use operator::{ENCODER_BITS, GLOVE_REFERENCE, GLOVE_TIPS, GLOVE_URDF, Operator, profile_shape};
pub use pca::pca_explained_variance;
pub use profile::OperatorProfile;
pub use replay::McapReplay;
pub use sequence::Sequence;
pub use source::{GloveSource, SourceDrops};
pub use split::Split;
pub use task::{Axis, TaskSpec};
pub use udp::{UdpCounters, UdpGloveBridge};

/// The glove's encoders in sample order (the glove URDF's joint order).
pub const ENCODER_NAMES: [&str; 11] = [
    "index_split",
    "index_bend",
    "middle_split",
    "middle_bend",
    "ring_split",
    "ring_bend",
    "little_split",
    "little_bend",
    "thumb_cmc_abduction",
    "thumb_cmc_flexion",
    "thumb_mcp_bend",
];

/// The common imports.
pub mod prelude {
    pub use crate::{Axis, GloveSource, ObjectSpec, Operator, OperatorProfile, Shape, TaskSpec};
}
