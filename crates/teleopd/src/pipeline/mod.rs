//! The stages' logic as plain structs driven by a time argument: the stage
//! processes run them on the monotonic clock, [`crate::lockstep`] runs them
//! in one thread on a simulated clock.

mod framed;
mod goal_rate;
mod haptics;
mod link_stage;
mod master_stage;
mod response_lag;
mod slave_stage;
mod tracking_trim;

pub use framed::Framed;
pub use goal_rate::GoalRate;
pub use haptics::{FeedbackRenderer, GLOVE_FINGER_SOURCE, HapticMapping};
pub use link_stage::LinkStage;
pub use master_stage::{GloveInput, MasterStage, make_predictor};
pub use response_lag::ResponseLag;
pub use slave_stage::{SlaveStage, object_model};
pub use tracking_trim::{DEFAULT_MAX_TRIM_NS, TrackingTrim};
