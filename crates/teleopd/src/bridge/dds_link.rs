//! `transport = "dds"`: the link stage of one site carries intents and hand
//! states between operator and robot hosts over DDS (ros2-client) instead
//! of iceoryx2. The operator site also runs the channel model
//! (`link.to_robot` before sending, `link.to_operator` after receiving), so
//! emulated impairment comes on top of the real network's; `ideal` leaves
//! only the real network.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use telehand_msgs::{HandState, Intent, services};

use super::config::Site;
use super::dds::{self, RosNode, in_namespace};
use crate::clock::{RateLoop, Window, now_ns};
use crate::config::{Config, Stage};
use crate::pipeline::LinkStage;
use crate::stages::Vitals;
use crate::transport::Transport;

/// A message on the DDS hop with the sender's monotonic send time, so the
/// receiver measures the hop itself (meaningful where both ends share a
/// clock: one machine, network namespaces; across real hosts only with
/// synchronised clocks, and then only approximately).
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct HopFrame<T> {
    /// Sender's CLOCK_MONOTONIC at publication (ns).
    pub sent_ns: u64,
    /// The message.
    pub msg: T,
}

impl ros2_client::Message for HopFrame<Intent> {}
impl ros2_client::Message for HopFrame<HandState> {}

/// Waits until `count()` is at least 1, or fails after `timeout`.
fn wait_matched(what: &str, count: impl Fn() -> usize, timeout: Duration, stop: &AtomicBool) -> Result<()> {
    let start = Instant::now();
    while count() == 0 {
        if stop.load(Ordering::Relaxed) {
            bail!("stopped while waiting for a DDS subscriber on {what}");
        }
        if start.elapsed() > timeout {
            bail!(
                "{what}: no DDS subscriber matched after {timeout:?} (is the far site running, on the same domain and network?)"
            );
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    Ok(())
}

/// `teleopd link` with `dds.transport = "dds"`.
pub fn run_link_dds(config: &Config, stop: Arc<AtomicBool>, end_ns: Option<u64>) -> Result<()> {
    let t = Transport::new("link", &config.run.ipc_namespace)?;
    let ns = &config.dds.namespace;
    let intent_topic = in_namespace(ns, dds::INTENT_HOP.role);
    let state_topic = in_namespace(ns, dds::HAND_STATE_HOP.role);
    let mut node = RosNode::open(&config.dds, &format!("teleopd_link_{:?}", config.dds.site).to_lowercase())?;
    let mut vitals = Vitals::new(&t, Stage::Link)?;
    let timeout = Duration::from_millis(config.run.handshake_timeout_ms);
    let expected = |s| {
        crate::stages::expected_subscribers(s, &config.run.stages)
            + crate::stages::bridge_subscribes(s, config) as usize
    };
    let stopped = || stop.load(Ordering::Relaxed);
    // Hop latency (ms) of what this site receives over DDS.
    let mut hop_ms = Window::new(1000);
    let mut rate = RateLoop::new(2000.0);
    match config.dds.site {
        Site::Operator => {
            let intents_in = t.subscriber::<Intent>(services::INTENT_TX)?;
            let states_out = t.publisher::<HandState>(services::HAND_STATE_RX)?;
            let intent_pub = node.publisher::<HopFrame<Intent>>(&intent_topic, &dds::INTENT_HOP)?;
            let state_sub = node.subscription::<HopFrame<HandState>>(&state_topic, &dds::HAND_STATE_HOP)?;
            states_out.handshake(expected(services::HAND_STATE_RX), timeout, &stopped)?;
            wait_matched(&intent_topic, || node.subscriptions_of(&intent_pub), timeout, &stop)?;
            tracing::info!("link (operator site): DDS peer matched on {intent_topic}");
            let mut link = LinkStage::new(&config.link.to_robot, &config.link.to_operator, config.run.seed)?;
            let (mut out_i, mut out_s) = (Vec::new(), Vec::new());
            let mut send_failures = 0u64;
            while !stop.load(Ordering::Relaxed) && end_ns.is_none_or(|e| now_ns() < e) {
                rate.wait();
                let now = now_ns();
                intents_in.drain(|i| link.push_intent(i, now))?;
                while let Some((f, _)) = state_sub.take().map_err(|e| anyhow::anyhow!("{state_topic}: {e:?}"))? {
                    hop_ms.push(now_ns().saturating_sub(f.sent_ns) as f64 * 1e-6);
                    link.push_state(f.msg, now);
                }
                link.pop(now, |i| out_i.push(i), |s| out_s.push(s));
                for i in out_i.drain(..) {
                    if intent_pub.publish(HopFrame { sent_ns: now_ns(), msg: i }).is_err() {
                        send_failures += 1;
                    }
                }
                for s in out_s.drain(..) {
                    states_out.send(s)?;
                }
                vitals.step_took(now_ns() - now);
                vitals.maybe_send(now, &rate, |s| {
                    s.latency_p50_ms = hop_ms.percentile(50.0);
                    s.latency_p99_ms = hop_ms.percentile(99.0);
                    s.rejected = link.corrupted_dropped + send_failures;
                })?;
            }
        }
        Site::Robot => {
            let states_in = t.subscriber::<HandState>(services::HAND_STATE_TX)?;
            let intents_out = t.publisher::<Intent>(services::INTENT_RX)?;
            let state_pub = node.publisher::<HopFrame<HandState>>(&state_topic, &dds::HAND_STATE_HOP)?;
            let intent_sub = node.subscription::<HopFrame<Intent>>(&intent_topic, &dds::INTENT_HOP)?;
            intents_out.handshake(expected(services::INTENT_RX), timeout, &stopped)?;
            wait_matched(&state_topic, || node.subscriptions_of(&state_pub), timeout, &stop)?;
            tracing::info!("link (robot site): DDS peer matched on {state_topic}");
            let mut received = 0u64;
            while !stop.load(Ordering::Relaxed) && end_ns.is_none_or(|e| now_ns() < e) {
                rate.wait();
                let now = now_ns();
                while let Some((f, _)) = intent_sub.take().map_err(|e| anyhow::anyhow!("{intent_topic}: {e:?}"))? {
                    hop_ms.push(now_ns().saturating_sub(f.sent_ns) as f64 * 1e-6);
                    intents_out.send(f.msg)?;
                    received += 1;
                }
                states_in.drain(|s| {
                    let _ = state_pub.publish(HopFrame { sent_ns: now_ns(), msg: s });
                })?;
                vitals.step_took(now_ns() - now);
                vitals.maybe_send(now, &rate, |s| {
                    s.latency_p50_ms = hop_ms.percentile(50.0);
                    s.latency_p99_ms = hop_ms.percentile(99.0);
                    s.lookahead = received.min(u32::MAX as u64) as u32;
                })?;
            }
        }
    }
    Ok(())
}
