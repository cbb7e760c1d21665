//! `[bridge]` and `[dds]`: the ROS 2 bridge's topics and inputs, and the
//! DDS participant and transport of the master→slave hops. Both sections
//! are optional in the TOML; their defaults leave ROS 2 off.

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};

use super::joint_map::{HandJointRow, JointMap};

/// Which transport carries intent and hand state between master and slave.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum HopTransport {
    /// Shared memory on one host (the link stage runs the channel model).
    #[default]
    Iceoryx2,
    /// DDS (RTPS over UDP, `ros2-client`): operator and robot on two hosts.
    Dds,
}

/// The side of the DDS hop this host's link stage serves.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Site {
    /// Operator host: intents from the master (through the channel model)
    /// out over DDS; hand states in from DDS (through the channel model) to
    /// the master.
    #[default]
    Operator,
    /// Robot host: intents in from DDS to the slave; hand states from the
    /// slave out over DDS.
    Robot,
}

/// `[dds]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct DdsConfig {
    /// Transport of the master→slave hops (intent out, hand state back).
    pub transport: HopTransport,
    /// With `transport = "dds"`: which side of the hop this host is.
    pub site: Site,
    /// DDS domain (ROS_DOMAIN_ID).
    pub domain_id: u16,
    /// Local IPv4/IPv6 addresses DDS may use for discovery and data; empty =
    /// every interface. The default keeps all traffic on loopback.
    pub networks: Vec<String>,
    /// ROS namespace of telehand's own topics.
    pub namespace: String,
}

impl Default for DdsConfig {
    fn default() -> Self {
        Self {
            transport: HopTransport::Iceoryx2,
            site: Site::Operator,
            domain_id: 0,
            networks: vec!["127.0.0.1".into()],
            namespace: "/telehand".into(),
        }
    }
}

/// `[bridge]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct BridgeConfig {
    /// Start the bridge stage with `teleopd run`.
    pub enabled: bool,
    /// Hand-state publication rate (Hz); the slave publishes at
    /// `slave.state_rate_hz`, the bridge forwards at most this often.
    pub joint_state_rate_hz: f64,
    /// Command publication rate (Hz) to the position controller.
    pub command_rate_hz: f64,
    /// Diagnostics publication rate (Hz).
    pub diagnostics_rate_hz: f64,
    /// Publish the commanded joint positions to `commands_topic` (a real
    /// hand's position controller obeys them).
    pub publish_commands: bool,
    /// The Wonik Allegro ROS 2 position controller's command topic.
    pub commands_topic: String,
    /// Haptic feedback for the operator's glove (`std_msgs/Float64MultiArray`,
    /// five values thumb to little, 0..1), as the master renders it.
    pub feedback_topic: String,
    /// The hand's joints as its driver knows them: for each of telehand's
    /// URDF joints, the driver's joint name and its position in the
    /// driver's command array (Wonik's Allegro V4, thumb first, by
    /// default). Joint states go out and come in by these names, commands
    /// go out in this order; checked at start-up ([`JointMap`]).
    pub hand_joints: Vec<HandJointRow>,
    /// Glove joint states in (sensor_msgs/JointState), with
    /// `master.glove_source = "ros"`.
    pub glove_topic: String,
    /// Glove encoder names in telehand's encoder order; a JointState is read
    /// by name, or by position when it carries no names.
    pub glove_joint_names: Vec<String>,
    /// The slave reports the object pose from `tracker_topic` instead of the plant's.
    pub tracker_input: bool,
    /// Object pose from an external tracker (geometry_msgs/PoseStamped).
    pub tracker_topic: String,
    /// The slave reports the joint state from `hand_state_topic` instead of the plant's.
    pub hand_input: bool,
    /// The real hand's joint states (sensor_msgs/JointState).
    pub hand_state_topic: String,
}

impl Default for BridgeConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            joint_state_rate_hz: 100.0,
            command_rate_hz: 100.0,
            diagnostics_rate_hz: 1.0,
            publish_commands: true,
            commands_topic: "/allegro_hand_position_controller/commands".into(),
            feedback_topic: "/glove_haptics_controller/commands".into(),
            hand_joints: HandJointRow::wonik_v4(),
            glove_topic: "/glove/joint_states".into(),
            glove_joint_names: telehand_glove::ENCODER_NAMES.map(String::from).to_vec(),
            tracker_input: false,
            tracker_topic: "/object_tracker/pose".into(),
            hand_input: false,
            hand_state_topic: "/joint_states".into(),
        }
    }
}

fn check_topic(key: &str, name: &str) -> Result<()> {
    let ok = name.starts_with('/')
        && name.len() > 1
        && !name.ends_with('/')
        && !name.contains("//")
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '/')
        && name.split('/').skip(1).all(|t| t.chars().next().is_some_and(|c| !c.is_ascii_digit()));
    if !ok {
        bail!("{key}: must be an absolute ROS 2 topic name such as \"/a/b_c\", got {name:?}");
    }
    Ok(())
}

impl DdsConfig {
    /// Checks names and addresses.
    pub fn validate(&self) -> Result<()> {
        check_topic("dds.namespace", &self.namespace)?;
        for (i, a) in self.networks.iter().enumerate() {
            if a.parse::<std::net::IpAddr>().is_err() {
                bail!("dds.networks[{i}]: must be an IP address, got {a:?}");
            }
        }
        if self.domain_id > 232 {
            bail!("dds.domain_id: must be in 0..=232, got {}", self.domain_id);
        }
        Ok(())
    }

    /// The parsed `networks`.
    pub fn addresses(&self) -> Vec<std::net::IpAddr> {
        self.networks.iter().filter_map(|a| a.parse().ok()).collect()
    }
}

impl BridgeConfig {
    /// `hand_joints` checked against the hand's URDF (every joint mapped
    /// once, to distinct driver names and command positions).
    pub fn hand_joint_map(&self) -> Result<JointMap> {
        let urdf = crate::config::hand_urdf_joint_names()?;
        let names: Vec<&str> = urdf.iter().map(String::as_str).collect();
        JointMap::new(&self.hand_joints, &names).map_err(|e| anyhow::anyhow!("bridge.hand_joints: {e}"))
    }

    /// Checks rates, names and topics.
    pub fn validate(&self) -> Result<()> {
        for (key, v) in [
            ("bridge.joint_state_rate_hz", self.joint_state_rate_hz),
            ("bridge.command_rate_hz", self.command_rate_hz),
            ("bridge.diagnostics_rate_hz", self.diagnostics_rate_hz),
        ] {
            crate::config::check::positive(key, v)?;
        }
        for (key, t) in [
            ("bridge.commands_topic", &self.commands_topic),
            ("bridge.feedback_topic", &self.feedback_topic),
            ("bridge.glove_topic", &self.glove_topic),
            ("bridge.tracker_topic", &self.tracker_topic),
            ("bridge.hand_state_topic", &self.hand_state_topic),
        ] {
            check_topic(key, t)?;
        }
        self.hand_joint_map()?;
        if self.glove_joint_names.len() != telehand_msgs::GLOVE_ENCODERS {
            bail!(
                "bridge.glove_joint_names: must name {} encoders, got {}",
                telehand_msgs::GLOVE_ENCODERS,
                self.glove_joint_names.len()
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        BridgeConfig::default().validate().unwrap();
        DdsConfig::default().validate().unwrap();
        let map = BridgeConfig::default().hand_joint_map().unwrap();
        assert_eq!(map.driver_names()[5], "ah_joint11");
        assert_eq!(map.command_index(12), 0, "joint_12, the thumb's first, is ah_joint00");
    }

    #[test]
    fn bad_topics_and_addresses_are_errors() {
        for t in ["relative", "/a//b", "/a/", "/1abc", "/a b"] {
            let c = BridgeConfig { glove_topic: t.into(), ..BridgeConfig::default() };
            assert!(c.validate().is_err(), "{t}");
        }
        let d = DdsConfig { networks: vec!["eth0".into()], ..DdsConfig::default() };
        assert!(format!("{:#}", d.validate().unwrap_err()).contains("dds.networks[0]"));
    }
}
