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
//! let map = teleopd::bridge::BridgeConfig::default().hand_joint_map().unwrap();
//! let mut state = HandState::default();
//! state.q[12] = 0.5; // URDF joint_12: the thumb's first joint
//! let js = convert::joint_state(&state, &map, &RosClock::with_offset(0));
//! assert_eq!((js.name[0].as_str(), js.position[0]), ("ah_joint00", 0.5));
//! assert_eq!(js.position.len(), 16);
//! ```

mod config;
pub mod convert;
pub mod dds;
mod dds_link;
mod glove;
pub mod joint_map;
mod robot_inputs;
pub mod ros_msgs;
mod stage;

pub use config::{BridgeConfig, DdsConfig, HopTransport, Site};
pub use dds_link::{HopFrame, run_link_dds};
pub use glove::RosGlove;
pub use joint_map::{HandJointRow, JointMap, JointMapError};
pub use robot_inputs::RobotInputs;
pub use stage::{run_bridge, sources};
