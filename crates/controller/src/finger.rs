//! The Allegro hand's four kinematic chains.

use serde::{Deserialize, Serialize};

/// One of the hand's serial chains (the Allegro's three fingers and thumb).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Finger {
    /// `joint_0..3`, tip frame `index_tip`.
    Index,
    /// `joint_4..7`, tip frame `middle_tip`.
    Middle,
    /// `joint_8..11`, tip frame `ring_tip`.
    Ring,
    /// `joint_12..15`, tip frame `thumb_tip`.
    Thumb,
}

impl Finger {
    /// All four chains.
    pub const ALL: [Finger; 4] = [Finger::Index, Finger::Middle, Finger::Ring, Finger::Thumb];

    /// The name of the fingertip frame (the centre of the fingertip sphere).
    pub fn tip_frame(self) -> &'static str {
        match self {
            Finger::Index => "index_tip",
            Finger::Middle => "middle_tip",
            Finger::Ring => "ring_tip",
            Finger::Thumb => "thumb_tip",
        }
    }

    /// A lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Finger::Index => "index",
            Finger::Middle => "middle",
            Finger::Ring => "ring",
            Finger::Thumb => "thumb",
        }
    }
}
