//! `transport = "dds"`: the link stage of one site carries intents and hand
//! states between operator and robot hosts over DDS (ros2-client) instead
//! of iceoryx2: the same [`LinkTask`] and runner as on one host, with DDS
//! ports for the far side. The operator site also runs the channel model
//! (`link.to_robot` before sending, `link.to_operator` after receiving), so
//! emulated impairment comes on top of the real network's; `ideal` leaves
//! only the real network.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use telehand_msgs::{HandState, Heartbeat, Intent, StageStats, services};

use super::config::Site;
use super::dds::{self, RosNode, in_namespace};
use crate::clock::{Window, now_ns};
use crate::config::{Config, Stage};
use crate::pipeline::LinkStage;
use crate::runner::{IpcPorts, LinkTask, Msg, Outbox, Ports, run_process};
use crate::stages::LINK_POLL_NS;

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

/// The far site over DDS.
enum FarSite {
    /// At the operator: intents leave over DDS, hand states arrive.
    Operator {
        intents: ros2_client::Publisher<HopFrame<Intent>>,
        states: ros2_client::Subscription<HopFrame<HandState>>,
    },
    /// At the robot: hand states leave over DDS, intents arrive.
    Robot { states: ros2_client::Publisher<HopFrame<HandState>>, intents: ros2_client::Subscription<HopFrame<Intent>> },
}

/// The link's [`Ports`] with the far site over DDS: this host's side on
/// iceoryx2 ([`IpcPorts`]: handshake, wake-ups of the master or slave it
/// delivers to, its own wake-up listener), the far side's stream in and
/// out over DDS, polled every [`LINK_POLL_NS`](crate::stages::LINK_POLL_NS).
/// What arrives over DDS enters the [`LinkTask`] as if sent on this host
/// (`INTENT_TX` at the robot, `HAND_STATE_TX` at the operator); what the
/// link delivers for the far side (`INTENT_RX` at the operator,
/// `HAND_STATE_RX` at the robot) leaves over DDS.
struct DdsLinkPorts {
    ipc: IpcPorts,
    far: FarSite,
    topics: (String, String),
    local: Outbox,
    /// Hop latency (ms) of what this site receives over DDS.
    hop_ms: Window,
    send_failures: u64,
    _node: RosNode,
}

impl Ports for DdsLinkPorts {
    fn wait_until(&mut self, deadline_ns: u64) {
        self.ipc.wait_until(deadline_ns);
    }

    fn receive(&mut self, now: u64, f: &mut dyn FnMut(&'static str, &Msg, u64)) -> Result<bool> {
        let readable = self.ipc.receive(now, f)?;
        match &self.far {
            FarSite::Operator { states, .. } => {
                while let Some((h, _)) = states.take().map_err(|e| anyhow::anyhow!("{}: {e:?}", self.topics.1))? {
                    self.hop_ms.push(now_ns().saturating_sub(h.sent_ns) as f64 * 1e-6);
                    f(services::HAND_STATE_TX, &Msg::HandState(h.msg), now);
                }
            }
            FarSite::Robot { intents, .. } => {
                while let Some((h, _)) = intents.take().map_err(|e| anyhow::anyhow!("{}: {e:?}", self.topics.0))? {
                    self.hop_ms.push(now_ns().saturating_sub(h.sent_ns) as f64 * 1e-6);
                    f(services::INTENT_TX, &Msg::Intent(h.msg), now);
                }
            }
        }
        Ok(readable)
    }

    fn send(&mut self, out: &mut Outbox) -> Result<()> {
        for &(service, msg) in out.items() {
            let sent = match (&self.far, service, msg) {
                (FarSite::Operator { intents, .. }, services::INTENT_RX, Msg::Intent(i)) => {
                    Some(intents.publish(HopFrame { sent_ns: now_ns(), msg: i }).is_ok())
                }
                (FarSite::Robot { states, .. }, services::HAND_STATE_RX, Msg::HandState(s)) => {
                    Some(states.publish(HopFrame { sent_ns: now_ns(), msg: s }).is_ok())
                }
                _ => None,
            };
            match sent {
                Some(ok) => self.send_failures += (!ok) as u64,
                None => self.local.push(service, msg),
            }
        }
        out.clear();
        self.ipc.send(&mut self.local)
    }

    fn send_vitals(&mut self, heartbeat: Heartbeat, mut stats: StageStats) -> Result<()> {
        // The hop's latency, not the (emulated) channel's.
        stats.latency_p50_ms = self.hop_ms.percentile(50.0);
        stats.latency_p99_ms = self.hop_ms.percentile(99.0);
        stats.rejected += self.send_failures;
        self.ipc.send_vitals(heartbeat, stats)
    }
}

/// `teleopd link` with `dds.transport = "dds"`: the [`LinkTask`] on the
/// monotonic clock with the DDS link ports (above). At the operator site it runs the
/// configured channel model; at the robot site both channels are `ideal`
/// (what arrives is delivered at once: the impairment is the operator
/// side's and the real network's).
pub fn run_link_dds(config: &Config, stop: Arc<AtomicBool>, end_ns: Option<u64>) -> Result<()> {
    crate::clock::precise_timers();
    let ns = &config.dds.namespace;
    let intent_topic = in_namespace(ns, dds::INTENT_HOP.role);
    let state_topic = in_namespace(ns, dds::HAND_STATE_HOP.role);
    let mut node = RosNode::open(&config.dds, &format!("teleopd_link_{:?}", config.dds.site).to_lowercase())?;
    let timeout = Duration::from_millis(config.run.handshake_timeout_ms);
    let (ipc, far, link) = match config.dds.site {
        Site::Operator => {
            let ipc = IpcPorts::new(Stage::Link, config)?
                .input::<Intent>(services::INTENT_TX)?
                .output::<HandState>(services::HAND_STATE_RX)?
                .woken(config.run.wait, Some(LINK_POLL_NS))?;
            let intents = node.publisher::<HopFrame<Intent>>(&intent_topic, &dds::INTENT_HOP)?;
            let states = node.subscription::<HopFrame<HandState>>(&state_topic, &dds::HAND_STATE_HOP)?;
            ipc.handshake(config, &stop)?;
            wait_matched(&intent_topic, || node.subscriptions_of(&intents), timeout, &stop)?;
            tracing::info!("link (operator site): DDS peer matched on {intent_topic}");
            let link = LinkStage::new(&config.link.to_robot, &config.link.to_operator, config.run.seed)?;
            (ipc, FarSite::Operator { intents, states }, link)
        }
        Site::Robot => {
            let ipc = IpcPorts::new(Stage::Link, config)?
                .input::<HandState>(services::HAND_STATE_TX)?
                .output::<Intent>(services::INTENT_RX)?
                .woken(config.run.wait, Some(LINK_POLL_NS))?;
            let states = node.publisher::<HopFrame<HandState>>(&state_topic, &dds::HAND_STATE_HOP)?;
            let intents = node.subscription::<HopFrame<Intent>>(&intent_topic, &dds::INTENT_HOP)?;
            ipc.handshake(config, &stop)?;
            wait_matched(&state_topic, || node.subscriptions_of(&states), timeout, &stop)?;
            tracing::info!("link (robot site): DDS peer matched on {state_topic}");
            (ipc, FarSite::Robot { states, intents }, LinkStage::new("ideal", "ideal", config.run.seed)?)
        }
    };
    let mut ports = DdsLinkPorts {
        ipc,
        far,
        topics: (intent_topic, state_topic),
        local: Outbox::default(),
        hop_ms: Window::new(1000),
        send_failures: 0,
        _node: node,
    };
    run_process(LinkTask::new(link), &mut ports, &stop, end_ns)?;
    Ok(())
}
