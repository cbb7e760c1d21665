//! `teleopd bridge`: publishes telehand's streams on ROS 2 (hand joint
//! states, estimated and predicted goal poses, the object pose, position
//! commands for the Wonik controller, diagnostics).

use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::Result;
use telehand_msgs::{HandCommand, HandState, HapticFeedback, Intent, StageStats, services};

use super::config::{HopTransport, Site};
use super::convert::{self, HAND_FRAME};
use super::dds::{self, RosClock, RosNode, in_namespace};
use super::ros_msgs::{DiagnosticArray, Float64MultiArray, JointState, PoseStamped};
use crate::clock::{RateLoop, now_ns};
use crate::config::{Config, Stage};
use crate::stages::VitalsPub;
use crate::transport::Transport;

/// Counts publications that failed (a reliable writer whose window stayed full).
#[derive(Default)]
struct Failures(u64);

impl Failures {
    fn check<T: std::fmt::Debug>(&mut self, what: &str, r: ros2_client::WriteResult<(), T>) {
        if let Err(e) = r {
            if self.0 == 0 {
                tracing::warn!("bridge: publishing {what} failed: {e:?}");
            }
            self.0 += 1;
        }
    }
}

/// The iceoryx2 services the bridge reads on this host: the master's
/// intents and the slave's hand states where those stages run here, the
/// link's deliveries where only the far side's stream arrives over DDS.
pub fn sources(config: &Config) -> (&'static str, &'static str) {
    let dds = config.dds.transport == HopTransport::Dds;
    let intent = if dds && config.dds.site == Site::Robot { services::INTENT_RX } else { services::INTENT_TX };
    let state =
        if dds && config.dds.site == Site::Operator { services::HAND_STATE_RX } else { services::HAND_STATE_TX };
    (intent, state)
}

/// Runs the bridge until `stop` (or `end_ns`).
pub fn run_bridge(config: &Config, stop: Arc<AtomicBool>, end_ns: Option<u64>) -> Result<()> {
    let b = &config.bridge;
    let t = Transport::new("bridge", &config.run.ipc_namespace)?;
    let (intent_service, state_service) = sources(config);
    let intents = t.subscriber::<Intent>(intent_service)?;
    let states = t.subscriber::<HandState>(state_service)?;
    let commands = t.subscriber::<HandCommand>(services::HAND_COMMAND)?;
    let stats = t.subscriber::<StageStats>(services::STAGE_STATS)?;
    // The master renders feedback where it runs: on this host unless it is the robot's.
    let operator_here = config.dds.transport != HopTransport::Dds || config.dds.site == Site::Operator;
    let feedback = if operator_here { Some(t.subscriber::<HapticFeedback>(services::FEEDBACK)?) } else { None };
    let mut vitals = VitalsPub::new(&t, Stage::Bridge)?;
    let joints = b.hand_joint_map()?;

    let ns = &config.dds.namespace;
    let mut node = RosNode::open(&config.dds, "teleopd_bridge")?;
    let joint_pub = node.publisher::<JointState>(&in_namespace(ns, dds::JOINT_STATES.role), &dds::JOINT_STATES)?;
    let est_pub = node.publisher::<PoseStamped>(&in_namespace(ns, dds::ESTIMATED_POSE.role), &dds::ESTIMATED_POSE)?;
    let pred_pub = node.publisher::<PoseStamped>(&in_namespace(ns, dds::PREDICTED_POSE.role), &dds::PREDICTED_POSE)?;
    let object_pub = node.publisher::<PoseStamped>(&in_namespace(ns, dds::OBJECT_POSE.role), &dds::OBJECT_POSE)?;
    let command_pub = if b.publish_commands {
        Some(node.publisher::<Float64MultiArray>(&b.commands_topic, &dds::COMMANDS)?)
    } else {
        None
    };
    let diag_pub = node.publisher::<DiagnosticArray>("/diagnostics", &dds::DIAGNOSTICS)?;
    let feedback_pub = match &feedback {
        Some(_) => Some(node.publisher::<Float64MultiArray>(&b.feedback_topic, &dds::FEEDBACK)?),
        None => None,
    };
    tracing::info!("bridge: publishing on ROS 2 domain {} under {ns}", config.dds.domain_id);

    let clock = RosClock::now();
    let period = |hz: f64| (1e9 / hz) as u64;
    let (state_every, command_every, diag_every) =
        (period(b.joint_state_rate_hz), period(b.command_rate_hz), period(b.diagnostics_rate_hz));
    let (mut next_state, mut next_command, mut next_diag) = (0u64, 0u64, 0u64);
    let mut latest_command: Option<HandCommand> = None;
    let mut latest_stats: BTreeMap<u32, (StageStats, u64)> = BTreeMap::new();
    let mut failures = Failures::default();
    let mut published = 0u64;
    let mut rate = RateLoop::new(500.0);
    while !stop.load(Ordering::Relaxed) && end_ns.is_none_or(|e| now_ns() < e) {
        rate.wait();
        let now = now_ns();
        intents.drain(|i| {
            failures.check(
                "estimated pose",
                est_pub.publish(convert::pose_stamped(&i.estimated, i.header.stamp_ns, &clock, HAND_FRAME)),
            );
            failures.check(
                "predicted pose",
                pred_pub.publish(convert::pose_stamped(
                    &i.predicted,
                    i.header.stamp_ns + i.lookahead_ns,
                    &clock,
                    HAND_FRAME,
                )),
            );
            published += 2;
        })?;
        let mut latest_state = None;
        states.drain(|s| latest_state = Some(s))?;
        if let Some(s) = latest_state.filter(|_| now >= next_state) {
            next_state = now + state_every;
            failures.check("joint states", joint_pub.publish(convert::joint_state(&s, &joints, &clock)));
            failures.check(
                "object pose",
                object_pub.publish(convert::pose_stamped(&s.object, s.header.stamp_ns, &clock, HAND_FRAME)),
            );
            published += 2;
        }
        commands.drain(|c| latest_command = Some(c))?;
        if let (Some(p), Some(c)) = (&command_pub, latest_command.take())
            && now >= next_command
        {
            next_command = now + command_every;
            failures.check("commands", p.publish(convert::position_command(&c, &joints)));
            published += 1;
        }
        if let (Some(sub), Some(p)) = (&feedback, &feedback_pub) {
            // Every rendered value, at the master's rate: a haptics
            // controller zeroes its output when these stop.
            sub.drain(|f| {
                failures.check("feedback", p.publish(convert::feedback(&f)));
                published += 1;
            })?;
        }
        stats.drain(|s| {
            latest_stats.insert(s.stage, (s, now));
        })?;
        if now >= next_diag && !latest_stats.is_empty() {
            next_diag = now + diag_every;
            let stale_after = 3 * config.run.heartbeat_timeout_ms * 1_000_000;
            let array = convert::diagnostics(
                latest_stats.values().map(|(s, at)| (s, now.saturating_sub(*at) > stale_after)),
                now,
                &clock,
            );
            failures.check("diagnostics", diag_pub.publish(array));
            published += 1;
        }
        vitals.vitals.step_took(now_ns() - now);
        let failed = failures.0;
        vitals.maybe_send(now, &rate, |s| s.rejected = failed)?;
    }
    tracing::info!("bridge: {published} messages published");
    Ok(())
}
