//! The DDS participant of one stage process, and every topic telehand
//! speaks with its type and QoS, in one table.

use std::time::Duration;

use anyhow::{Context as _, Result, anyhow};
use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile};

use super::config::DdsConfig;

/// Which way a topic flows, seen from telehand.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// telehand publishes.
    Out,
    /// telehand subscribes.
    In,
}

/// The QoS classes telehand uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QosClass {
    /// `rclcpp::SensorDataQoS`: best-effort, volatile, keep last 5. A late or
    /// lost sample is worth nothing once the next one is out.
    SensorData,
    /// ROS 2's default: reliable, volatile, keep last 10. Commands and
    /// diagnostics must not silently vanish.
    Reliable,
    /// The master→slave intent hop: reliable, volatile, keep last 16 (the
    /// slave applies only the newest intent, so a deeper queue only adds
    /// head-of-line delay).
    Control,
}

impl QosClass {
    /// The ros2-client profile.
    pub fn profile(self) -> QosProfile {
        let base = QosProfile::subscription_default().durability(Durability::Volatile);
        match self {
            QosClass::SensorData => base.reliability_best_effort().history(History::KeepLast { depth: 5 }),
            QosClass::Reliable => base
                .reliability_reliable(WhenFull::Wait(Duration::from_millis(10)))
                .history(History::KeepLast { depth: 10 }),
            QosClass::Control => base
                .reliability_reliable(WhenFull::Wait(Duration::from_millis(2)))
                .history(History::KeepLast { depth: 16 }),
        }
    }

    /// For the docs table.
    pub fn describe(self) -> &'static str {
        match self {
            QosClass::SensorData => "best-effort, volatile, keep last 5",
            QosClass::Reliable => "reliable, volatile, keep last 10",
            QosClass::Control => "reliable, volatile, keep last 16",
        }
    }
}

/// One topic: where it flows, its ROS 2 type and its QoS.
#[derive(Clone, Copy, Debug)]
pub struct TopicSpec {
    /// Key in this table (and what the topic carries).
    pub role: &'static str,
    /// ROS 2 package of the type.
    pub package: &'static str,
    /// ROS 2 type name.
    pub type_name: &'static str,
    /// QoS.
    pub qos: QosClass,
    /// Publish or subscribe.
    pub direction: Direction,
}

/// Hand joint states of the slave (simulated or real hand).
pub const JOINT_STATES: TopicSpec = TopicSpec {
    role: "joint_states",
    package: "sensor_msgs",
    type_name: "JointState",
    qos: QosClass::SensorData,
    direction: Direction::Out,
};
/// The estimated goal pose of the held object.
pub const ESTIMATED_POSE: TopicSpec = TopicSpec {
    role: "intent/estimated_pose",
    package: "geometry_msgs",
    type_name: "PoseStamped",
    qos: QosClass::SensorData,
    direction: Direction::Out,
};
/// The predicted goal pose.
pub const PREDICTED_POSE: TopicSpec = TopicSpec { role: "intent/predicted_pose", ..ESTIMATED_POSE };
/// The held object's pose as the slave measures it.
pub const OBJECT_POSE: TopicSpec = TopicSpec { role: "object_pose", ..ESTIMATED_POSE };
/// Commanded joint positions for the Wonik position controller.
pub const COMMANDS: TopicSpec = TopicSpec {
    role: "commands",
    package: "std_msgs",
    type_name: "Float64MultiArray",
    qos: QosClass::Reliable,
    direction: Direction::Out,
};
/// Haptic feedback for the operator's glove (five values, thumb to
/// little), the form a glove haptics controller (ForwardCommandController)
/// takes; reliable so a controller with the default QoS matches.
pub const FEEDBACK: TopicSpec = TopicSpec { role: "feedback", ..COMMANDS };
/// Stage health and figures, on the ROS-wide `/diagnostics`.
pub const DIAGNOSTICS: TopicSpec = TopicSpec {
    role: "diagnostics",
    package: "diagnostic_msgs",
    type_name: "DiagnosticArray",
    qos: QosClass::Reliable,
    direction: Direction::Out,
};
/// A glove with a ROS 2 driver.
pub const GLOVE_IN: TopicSpec = TopicSpec { role: "glove", direction: Direction::In, ..JOINT_STATES };
/// An external object tracker (the paper's camera).
pub const TRACKER_IN: TopicSpec = TopicSpec { role: "tracker", direction: Direction::In, ..ESTIMATED_POSE };
/// The real hand's joint states.
pub const HAND_IN: TopicSpec = TopicSpec { role: "hand_state", direction: Direction::In, ..JOINT_STATES };
/// Intents over the operator→robot hop (transport = "dds").
pub const INTENT_HOP: TopicSpec = TopicSpec {
    role: "link/intent",
    package: "telehand_msgs",
    type_name: "Intent",
    qos: QosClass::Control,
    direction: Direction::Out,
};
/// Hand states over the robot→operator hop (transport = "dds").
pub const HAND_STATE_HOP: TopicSpec = TopicSpec {
    role: "link/hand_state",
    package: "telehand_msgs",
    type_name: "HandState",
    qos: QosClass::SensorData,
    direction: Direction::Out,
};

/// Every topic, for the docs and the tests.
pub const ALL_TOPICS: [TopicSpec; 12] = [
    JOINT_STATES,
    ESTIMATED_POSE,
    PREDICTED_POSE,
    OBJECT_POSE,
    COMMANDS,
    FEEDBACK,
    DIAGNOSTICS,
    GLOVE_IN,
    TRACKER_IN,
    HAND_IN,
    INTENT_HOP,
    HAND_STATE_HOP,
];

/// `namespace` + `/` + `role`, e.g. `/telehand/intent/estimated_pose`.
pub fn in_namespace(namespace: &str, role: &str) -> String {
    format!("{}/{role}", namespace.trim_end_matches('/'))
}

/// The DDS topic name ros2-client gives a ROS 2 topic (`rt` + name).
pub fn dds_topic_name(ros_name: &str) -> String {
    format!("rt{ros_name}")
}

/// A ROS 2 node on its own DDS participant, with its spinner (which tracks
/// matched peers) on a background thread.
pub struct RosNode {
    node: Node,
}

impl RosNode {
    /// A node `name` in the namespace of `dds`, on the configured domain and
    /// network addresses. No rosout, no parameter services.
    pub fn open(dds: &DdsConfig, name: &str) -> Result<Self> {
        let mut b = DomainParticipantBuilder::new(dds.domain_id);
        let addrs = dds.addresses();
        if !addrs.is_empty() {
            b = b.with_only_networks(addrs);
        }
        let participant = b.build().map_err(|e| anyhow!("DDS participant (domain {}): {e:?}", dds.domain_id))?;
        let context = Context::from_domain_participant(participant).map_err(|e| anyhow!("ROS 2 context: {e:?}"))?;
        let node_name = NodeName::new(&dds.namespace, name).map_err(|e| anyhow!("node name {name}: {e:?}"))?;
        let options = NodeOptions::new().enable_rosout(false).start_parameter_services(false);
        let mut node = context.new_node(node_name, options).map_err(|e| anyhow!("ROS 2 node {name}: {e:?}"))?;
        let spinner = node.spinner().map_err(|e| anyhow!("ROS 2 spinner: {e:?}"))?;
        std::thread::Builder::new()
            .name(format!("ros2-spin-{name}"))
            .spawn(move || {
                if let Err(e) = futures::executor::block_on(spinner.spin()) {
                    tracing::warn!("ROS 2 spinner stopped: {e:?}");
                }
            })
            .context("starting the ROS 2 spinner thread")?;
        Ok(Self { node })
    }

    fn topic(&self, full_name: &str, spec: &TopicSpec) -> Result<ros2_client::dds::rustdds::Topic> {
        let name = Name::parse(full_name).map_err(|e| anyhow!("topic name {full_name}: {e:?}"))?;
        self.node
            .create_topic(&name, MessageTypeName::new(spec.package, spec.type_name), &spec.qos.profile())
            .map_err(|e| anyhow!("topic {full_name}: {e:?}"))
    }

    /// A publisher of `T` on `full_name` with the spec's type and QoS.
    pub fn publisher<T: serde::Serialize>(
        &mut self,
        full_name: &str,
        spec: &TopicSpec,
    ) -> Result<ros2_client::Publisher<T>> {
        let topic = self.topic(full_name, spec)?;
        self.node.create_publisher(&topic, None).map_err(|e| anyhow!("publisher on {full_name}: {e:?}"))
    }

    /// A subscription of `T` on `full_name` with the spec's type and QoS.
    pub fn subscription<T: 'static>(
        &mut self,
        full_name: &str,
        spec: &TopicSpec,
    ) -> Result<ros2_client::Subscription<T>> {
        let topic = self.topic(full_name, spec)?;
        self.node.create_subscription(&topic, None).map_err(|e| anyhow!("subscription on {full_name}: {e:?}"))
    }

    /// Matched remote subscriptions of `p`.
    pub fn subscriptions_of<T: serde::Serialize>(&self, p: &ros2_client::Publisher<T>) -> usize {
        p.get_subscription_count(&self.node)
    }
}

/// Maps the monotonic stamps of telehand's messages to ROS time (the system
/// clock) and back, by the offset between the two clocks at creation.
#[derive(Clone, Copy, Debug)]
pub struct RosClock {
    offset_ns: i128,
}

impl RosClock {
    /// The offset now.
    pub fn now() -> Self {
        let wall = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default().as_nanos();
        Self { offset_ns: wall as i128 - crate::clock::now_ns() as i128 }
    }

    /// A fixed offset (tests).
    pub fn with_offset(offset_ns: i128) -> Self {
        Self { offset_ns }
    }

    /// Monotonic ns → ROS time ns.
    pub fn to_ros(&self, mono_ns: u64) -> u64 {
        (mono_ns as i128 + self.offset_ns).max(0) as u64
    }

    /// ROS time ns → monotonic ns.
    pub fn to_mono(&self, ros_ns: u64) -> u64 {
        (ros_ns as i128 - self.offset_ns).max(0) as u64
    }
}
