//! Every message that crosses a process boundary in telehand.
//!
//! Each is fixed-size, `#[repr(C)]` without padding (checked at compile time
//! by `bytemuck::Pod`), `ZeroCopySend` for iceoryx2 with the feature
//! `iceoryx2` (plain data without it), and opens with a
//! [`Header`]: a sequence number and the monotonic time (ns) of the sample
//! it derives from. All byte encoding (MCAP records, the link emulator's
//! bit flips, the UDP glove bridge's payload) goes through [`Wire`].
//!
//! ```
//! use telehand_msgs::{GloveSample, Header, Wire, GLOVE_ENCODERS};
//!
//! let mut s = GloveSample::default();
//! s.header = Header { seq: 7, stamp_ns: 1_000_000 };
//! s.encoders = [0.1; GLOVE_ENCODERS];
//! let bytes = s.to_bytes().to_vec();
//! let back = GloveSample::from_bytes(&bytes).unwrap();
//! assert_eq!(back.header.seq, 7);
//! assert!(back.validate().is_ok());
//! ```
#![warn(missing_docs)]

mod messages;
pub mod services;
mod wire;

/// iceoryx2's zero-copy marker, derived on every message with the feature
/// `iceoryx2` (the types are plain data without it).
#[cfg(feature = "iceoryx2")]
pub use iceoryx2::prelude::ZeroCopySend;
pub use messages::*;
pub use wire::{Wire, WireError};

/// Encoders of the Dexmo glove.
pub const GLOVE_ENCODERS: usize = 11;
/// Joints of the Allegro hand.
pub const HAND_JOINTS: usize = 16;
/// Samples of the predicted trajectory an [`Intent`] carries.
pub const INTENT_HORIZON: usize = 40;
/// Fingers of the operator's glove that get haptic feedback, in this order:
/// thumb, index, middle, ring, little ([`FEEDBACK_FINGER_NAMES`]).
pub const FEEDBACK_FINGERS: usize = 5;
/// The glove fingers of [`HandState::feedback`] and [`HapticFeedback::values`].
pub const FEEDBACK_FINGER_NAMES: [&str; FEEDBACK_FINGERS] = ["thumb", "index", "middle", "ring", "little"];

/// The MCAP message encoding telehand records with: JSON of the message's
/// fields (field names as in the Rust structs), which Foxglove opens with the
/// JSON Schema that `teleopd` writes beside it. Floats round-trip exactly.
pub const MCAP_MESSAGE_ENCODING: &str = "json";
