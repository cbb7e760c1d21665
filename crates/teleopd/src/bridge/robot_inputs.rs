//! The robot site's ROS 2 inputs: the object pose from an external tracker
//! (the paper's camera) and the real hand's joint states. They replace the
//! plant's figures in the hand state the slave reports.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use telehand_kinematics::spatial::log_so3;
use telehand_msgs::{HandState, PoseMsg};

use super::convert::{self, HandJoints};
use super::dds::{self, RosNode};
use super::ros_msgs::{JointState, PoseStamped};
use crate::config::Config;

fn rotation(p: &PoseMsg) -> Matrix3<f64> {
    let [x, y, z, w] = p.orientation;
    UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)).to_rotation_matrix().into_inner()
}

/// Tracker and hand subscriptions, with the newest value of each.
pub struct RobotInputs {
    _node: RosNode,
    tracker: Option<ros2_client::Subscription<PoseStamped>>,
    hand: Option<ros2_client::Subscription<JointState>>,
    joints_by_name: super::JointMap,
    object: Option<PoseMsg>,
    reference: Option<Matrix3<f64>>,
    joints: Option<HandJoints>,
    /// Messages refused (non-finite pose, unknown joint names, read errors).
    pub rejected: u64,
}

impl RobotInputs {
    /// `None` unless `bridge.tracker_input` or `bridge.hand_input` is set.
    pub fn from_config(config: &Config) -> anyhow::Result<Option<Self>> {
        let b = &config.bridge;
        if !b.tracker_input && !b.hand_input {
            return Ok(None);
        }
        let mut node = RosNode::open(&config.dds, "teleopd_robot_inputs")?;
        let tracker = if b.tracker_input {
            tracing::info!("slave: object pose from ROS 2 topic {}", b.tracker_topic);
            Some(node.subscription::<PoseStamped>(&b.tracker_topic, &dds::TRACKER_IN)?)
        } else {
            None
        };
        let hand = if b.hand_input {
            tracing::info!("slave: joint state from ROS 2 topic {}", b.hand_state_topic);
            Some(node.subscription::<JointState>(&b.hand_state_topic, &dds::HAND_IN)?)
        } else {
            None
        };
        Ok(Some(Self {
            _node: node,
            tracker,
            hand,
            joints_by_name: b.hand_joint_map()?,
            object: None,
            reference: None,
            joints: None,
            rejected: 0,
        }))
    }

    /// Takes everything that arrived; keeps the newest of each.
    pub fn poll(&mut self) {
        if let Some(sub) = &self.tracker {
            loop {
                match sub.take() {
                    Ok(Some((p, _))) => match convert::pose_from_ros(&p.pose) {
                        Some(m) => self.object = Some(m),
                        None => self.rejected += 1,
                    },
                    Ok(None) => break,
                    Err(_) => {
                        self.rejected += 1;
                        break;
                    }
                }
            }
        }
        if let Some(sub) = &self.hand {
            loop {
                match sub.take() {
                    Ok(Some((js, _))) => match self.joints_by_name.read_joint_state(&js) {
                        Ok(j) if j.0.iter().chain(&j.1).chain(&j.2).all(|x| x.is_finite()) => self.joints = Some(j),
                        other => {
                            if self.rejected == 0 {
                                let why = other.err().map_or("a value is not finite".to_string(), |e| e.to_string());
                                tracing::warn!("slave: hand joint state refused (bridge.hand_joints): {why}");
                            }
                            self.rejected += 1
                        }
                    },
                    Ok(None) => break,
                    Err(_) => {
                        self.rejected += 1;
                        break;
                    }
                }
            }
        }
    }

    /// The newest tracked object pose, if any arrived.
    pub fn object(&self) -> Option<PoseMsg> {
        self.object
    }

    /// The newest real joint state, if any arrived.
    pub fn joints(&self) -> Option<&HandJoints> {
        self.joints.as_ref()
    }

    /// Overwrites the plant's figures in `state` with what arrived. The
    /// tracker's first pose is the reference grasp: `object_rotation` is the
    /// rotation since then, as the plant reports it since its grasp.
    pub fn apply(&mut self, state: &mut HandState) {
        if let Some(p) = self.object {
            let r = rotation(&p);
            let r0 = *self.reference.get_or_insert(r);
            state.object = p;
            let w: Vector3<f64> = log_so3(&(r * r0.transpose()));
            state.object_rotation = w.into();
        }
        if let Some((q, qd, tau)) = self.joints {
            state.q = q;
            state.qd = qd;
            state.tau = tau;
        }
    }
}
