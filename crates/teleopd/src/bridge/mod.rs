//! ROS 2 interop with `ros2-client` (pure Rust DDS; no ROS installation):
//!
//! - the **bridge stage** (`teleopd bridge`, started by `teleopd run` when
//!   `bridge.enabled`) publishes hand joint states, the estimated and
//!   predicted goal poses, the object pose, position commands for the Wonik
//!   Allegro controller and diagnostics, all with standard message types;
//! - **inputs**: a glove with a ROS 2 driver ([`RosGlove`], the master's
//!   `GloveInput::Live`), an external object tracker and the real hand's
//!   joint states ([`RobotInputs`], at the slave);
//! - the **DDS hop** ([`run_link_dds`]): with `dds.transport = "dds"` the
//!   link stages of an operator host and a robot host carry intents and hand
//!   states over DDS instead of iceoryx2.
//!
//! Topics, types and QoS are in one table ([`dds::ALL_TOPICS`]); see
//! docs/ros2.md.
//!
//! ```
//! use teleopd::bridge::{convert, dds::RosClock};
//! use telehand_msgs::HandState;
//!
//! let names = teleopd::bridge::BridgeConfig::default().hand_joint_names;
//! let js = convert::joint_state(&HandState::default(), &names, &RosClock::with_offset(0));
//! assert_eq!(js.name[0], "ah_joint00");
//! assert_eq!(js.position.len(), 16);
//! ```

mod config;
pub mod convert;
pub mod dds;
mod dds_link;
mod glove;
mod robot_inputs;
pub mod ros_msgs;
mod stage;

pub use config::{BridgeConfig, DdsConfig, HopTransport, Site};
pub use dds_link::{HopFrame, run_link_dds};
pub use glove::RosGlove;
pub use robot_inputs::RobotInputs;
pub use stage::{run_bridge, sources};
