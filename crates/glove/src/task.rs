//! What the synthetic operator does with the object.

use serde::{Deserialize, Serialize};

/// A rotation axis of the held object, in the glove's palm frame (x palm
/// normal, z along the fingers).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// About the palm normal.
    X,
    /// About the palm's lateral axis (across the fingers).
    Y,
    /// About the fingers' direction.
    Z,
}

impl Axis {
    /// All three.
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// `x`, `y` or `z`.
    pub fn name(self) -> &'static str {
        ["x", "y", "z"][self.index()]
    }
}

/// One task (episode): move-and-wait rotations about one axis for a
/// while, sampled at a rate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskSpec {
    /// Rotation axis.
    pub axis: Axis,
    /// Length of the episode (s).
    pub duration_s: f64,
    /// Sample rate (Hz); 100 by default.
    pub rate_hz: f64,
    /// Time stamp of the first sample (ns).
    pub start_ns: u64,
    /// Task number carried in every sample.
    pub task_id: u32,
}

impl TaskSpec {
    /// A 20 s task about `axis` at 100 Hz starting at t = 0.
    pub fn new(axis: Axis) -> Self {
        Self { axis, duration_s: 20.0, rate_hz: 100.0, start_ns: 0, task_id: 0 }
    }

    /// Sets the duration (s).
    pub fn with_duration(mut self, s: f64) -> Self {
        self.duration_s = s;
        self
    }

    /// Sets the rate (Hz).
    pub fn with_rate(mut self, hz: f64) -> Self {
        self.rate_hz = hz;
        self
    }

    /// Sets the task number.
    pub fn with_task_id(mut self, id: u32) -> Self {
        self.task_id = id;
        self
    }

    /// Number of samples in the episode.
    pub fn samples(&self) -> usize {
        (self.duration_s * self.rate_hz).round().max(0.0) as usize
    }
}
