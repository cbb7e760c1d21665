//! A glove with a ROS 2 driver: `sensor_msgs/JointState` in, glove samples out.

use telehand_glove::{GloveError, GloveSource};
use telehand_msgs::GloveSample;

use super::convert;
use super::dds::{self, RosClock, RosNode};
use super::ros_msgs::JointState;
use crate::config::Config;

/// Glove samples from `bridge.glove_topic`, mapped by joint name
/// (`bridge.glove_joint_names`) and restamped onto the monotonic clock.
/// A message that cannot be mapped is counted in [`RosGlove::rejected`]
/// and skipped; it never reaches the estimator.
pub struct RosGlove {
    _node: RosNode,
    sub: ros2_client::Subscription<JointState>,
    names: Vec<String>,
    clock: RosClock,
    seq: u64,
    /// Messages that could not be read as a glove sample.
    pub rejected: u64,
}

impl RosGlove {
    /// Subscribes to the configured glove topic.
    pub fn open(config: &Config) -> anyhow::Result<Self> {
        let mut node = RosNode::open(&config.dds, "teleopd_glove")?;
        let sub = node.subscription::<JointState>(&config.bridge.glove_topic, &dds::GLOVE_IN)?;
        tracing::info!("master: glove from ROS 2 topic {}", config.bridge.glove_topic);
        Ok(Self {
            _node: node,
            sub,
            names: config.bridge.glove_joint_names.clone(),
            clock: RosClock::now(),
            seq: 0,
            rejected: 0,
        })
    }
}

impl GloveSource for RosGlove {
    fn drops(&self) -> telehand_glove::SourceDrops {
        telehand_glove::SourceDrops { malformed: self.rejected, ..Default::default() }
    }

    fn next_sample(&mut self) -> telehand_glove::Result<Option<GloveSample>> {
        loop {
            let taken = self.sub.take().map_err(|e| GloveError::Socket(std::io::Error::other(format!("{e:?}"))))?;
            let Some((js, _info)) = taken else { return Ok(None) };
            match convert::glove_sample(&js, &self.names, self.seq, &self.clock) {
                Ok(s) => {
                    self.seq += 1;
                    return Ok(Some(s));
                }
                Err(e) => {
                    if self.rejected == 0 {
                        tracing::warn!("glove JointState rejected: {e}");
                    }
                    self.rejected += 1;
                }
            }
        }
    }
}
