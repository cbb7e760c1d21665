//! The stage processes: master, link and slave each run their
//! [`runner`](crate::runner) stage on the monotonic clock over iceoryx2
//! ([`run_process`]); the recorder has a loop of its own. Each publishes
//! heartbeats and statistics and exits cleanly when `stop` turns true
//! (SIGINT/SIGTERM).

use anyhow::{Context, Result};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use telehand_msgs::{GloveSample, HandCommand, HandState, HapticFeedback, Heartbeat, Intent, StageStats, services};

use crate::clock::{RateLoop, now_ns};
use crate::config::{Config, GloveSourceKind, Stage};
use crate::pipeline::{GloveInput, LinkStage};
use crate::recorder::Recorder;
use crate::runner::{IpcPorts, LinkTask, MasterTask, OutPort, SlaveTask, Stage as _, Vitals, run_process};
use crate::transport::{Pub, Sub, Transport, WaitMode};

/// Subscribers each publisher waits for before its first sample, given the
/// stages configured.
pub fn expected_subscribers(service: &str, stages: &[Stage]) -> usize {
    let has = |s| stages.contains(&s) as usize;
    let record = has(Stage::Record);
    match service {
        services::GLOVE => record,
        services::HAND_COMMAND => record + has(Stage::Plant),
        services::PLANT_STATE => has(Stage::Slave) + record,
        services::INTENT_TX | services::HAND_STATE_TX => has(Stage::Link) + record,
        services::INTENT_RX => has(Stage::Slave) + record,
        services::HAND_STATE_RX => has(Stage::Master) + record,
        services::FEEDBACK => record,
        // (The bridge's subscriptions: `bridge_subscribes`.)
        _ => 0,
    }
}

/// A publisher of heartbeats and statistics for a stage loop of its own
/// (the recorder's, the bridge's); the runner's stages send theirs
/// through their ports.
pub(crate) struct VitalsPub {
    pub(crate) vitals: Vitals,
    heartbeat: Pub<Heartbeat>,
    stats: Pub<StageStats>,
}

impl VitalsPub {
    pub(crate) fn new(t: &Transport, stage: Stage) -> Result<Self> {
        Ok(Self {
            vitals: Vitals::new(stage, std::process::id()),
            heartbeat: t.publisher(services::HEARTBEAT)?,
            stats: t.publisher(services::STAGE_STATS)?,
        })
    }

    /// Every 100 ms: a heartbeat and the statistics `fill` completes, with
    /// the loop's ticks and misses.
    pub(crate) fn maybe_send(&mut self, now: u64, rate: &RateLoop, fill: impl FnOnce(&mut StageStats)) -> Result<()> {
        let Some((heartbeat, mut s)) = self.vitals.due(now) else { return Ok(()) };
        (s.iterations, s.deadline_misses) = (rate.ticks, rate.misses);
        fill(&mut s);
        self.heartbeat.send(heartbeat)?;
        self.stats.send(s)
    }
}

/// Whether the bridge (`bridge.enabled` or listed in `run.stages`)
/// subscribes to `service`: a publisher must wait for it too, or the
/// bridge's subscriber could stand in for the recorder's in the count and
/// the recording would miss the first samples.
pub(crate) fn bridge_subscribes(service: &str, config: &Config) -> bool {
    if !config.bridge.enabled && !config.run.stages.contains(&Stage::Bridge) {
        return false;
    }
    let (intents, states) = crate::bridge::sources(config);
    [intents, states, services::HAND_COMMAND, services::FEEDBACK].contains(&service)
}

/// `teleopd master`: [`MasterTask`] on the monotonic clock over iceoryx2
/// (the glove: synthetic, ROS 2 or UDP, `master.glove_source`).
pub fn run_master(config: &Config, stop: Arc<AtomicBool>, end_ns: Option<u64>) -> Result<()> {
    crate::clock::precise_timers();
    let feedback_udp = match config.master.feedback_udp.as_str() {
        "" => None,
        to => {
            let to: std::net::SocketAddr = std::net::ToSocketAddrs::to_socket_addrs(to)
                .ok()
                .and_then(|mut a| a.next())
                .with_context(|| format!("master.feedback_udp {to}"))?;
            let bind = if to.is_ipv4() { "0.0.0.0:0" } else { "[::]:0" };
            let socket = std::net::UdpSocket::bind(bind).context("feedback UDP socket")?;
            socket.set_nonblocking(true).context("feedback UDP socket")?;
            tracing::info!("master: haptic feedback datagrams to udp {to}");
            Some(OutPort::UdpFeedback { socket, to, failures: 0 })
        }
    };
    let mut ports = IpcPorts::new(Stage::Master, config)?
        .input::<HandState>(services::HAND_STATE_RX)?
        .output::<GloveSample>(services::GLOVE)?
        .output::<Intent>(services::INTENT_TX)?
        .output::<HapticFeedback>(services::FEEDBACK)?
        // Woken when the link delivers a hand state, so its arrival time
        // (and the round trip the lookahead comes from) is not rounded up
        // to the next glove tick; the master's own wake-ups carry no
        // latency target, so it never spins.
        .woken(WaitMode::Event, None)?;
    if let Some(udp) = feedback_udp {
        ports = ports.output_to(services::FEEDBACK, udp);
    }
    ports.handshake(config, &stop)?;
    let input = match config.master.glove_source {
        GloveSourceKind::Synthetic => GloveInput::Synthetic,
        GloveSourceKind::Ros => GloveInput::Live(Box::new(crate::bridge::RosGlove::open(config)?)),
        GloveSourceKind::Udp => {
            let bridge = telehand_glove::UdpGloveBridge::bind(&config.master.udp_bind)
                .with_context(|| format!("master.udp_bind {}", config.master.udp_bind))?
                .with_max_age((config.master.glove_max_age_ms * 1e6) as u64);
            tracing::info!("master: glove datagrams on udp {}", config.master.udp_bind);
            GloveInput::Live(Box::new(bridge))
        }
    };
    let master = MasterTask::new(&config.master, config.run.seed, input, now_ns())?;
    // A UDP glove's socket wakes the master too: its samples go through the
    // estimator as they arrive, not at the next glove tick.
    let mut ports = ports.watch(master.readable_fd());
    run_process(master, &mut ports, &stop, end_ns)?;
    let failures = ports.udp_failures();
    if failures > 0 {
        tracing::warn!("master: {failures} feedback datagrams could not be sent");
    }
    Ok(())
}

/// The link's fallback poll: a wake-up lost costs at most this (ns).
pub const LINK_POLL_NS: u64 = 500_000;

/// `teleopd link`: [`LinkTask`] on the monotonic clock over iceoryx2, or
/// with `dds.transport = "dds"` over DDS ([`crate::bridge::run_link_dds`]).
/// Event-driven: woken when the master or the slave sends, and timed to
/// the next delivery the channel model schedules.
pub fn run_link(config: &Config, stop: Arc<AtomicBool>, end_ns: Option<u64>) -> Result<()> {
    if config.dds.transport == crate::bridge::HopTransport::Dds {
        return crate::bridge::run_link_dds(config, stop, end_ns);
    }
    crate::clock::precise_timers();
    let mut ports = IpcPorts::new(Stage::Link, config)?
        .input::<Intent>(services::INTENT_TX)?
        .input::<HandState>(services::HAND_STATE_TX)?
        .output::<Intent>(services::INTENT_RX)?
        .output::<HandState>(services::HAND_STATE_RX)?
        .woken(config.run.wait, Some(LINK_POLL_NS))?;
    ports.handshake(config, &stop)?;
    let link = LinkStage::new(&config.link.to_robot, &config.link.to_operator, config.run.seed)?;
    run_process(LinkTask::new(link), &mut ports, &stop, end_ns)?;
    Ok(())
}

/// `teleopd slave`: [`SlaveTask`] on the monotonic clock over iceoryx2
/// (with `slave.plant = "external"`, the plant process's `PLANT_STATE`
/// in, the ROS 2 robot inputs if configured).
pub fn run_slave(config: &Config, stop: Arc<AtomicBool>, end_ns: Option<u64>) -> Result<()> {
    crate::clock::precise_timers();
    let mut ports = IpcPorts::new(Stage::Slave, config)?.input::<Intent>(services::INTENT_RX)?;
    if config.slave.plant == crate::config::PlantKind::External {
        ports = ports.input::<HandState>(services::PLANT_STATE)?;
    }
    let ports = ports
        .output::<HandCommand>(services::HAND_COMMAND)?
        .output::<HandState>(services::HAND_STATE_TX)?
        // Woken as soon as the link delivers an intent.
        .woken(config.run.wait, None)?;
    ports.handshake(config, &stop)?;
    let slave = SlaveTask::new(&config.slave, now_ns())?;
    let mut ports = ports.with_robot_inputs(crate::bridge::RobotInputs::from_config(config)?);
    run_process(slave, &mut ports, &stop, end_ns)?;
    Ok(())
}

/// Writes every message queued on `sub` to `topic`, stamped by `stamp`.
/// After a write error the rest are drained unwritten and the first error
/// is returned: the caller finishes the file and the stage restarts with a
/// new one.
fn record_queued<T>(sub: &Sub<T>, rec: &mut Recorder, topic: &'static str, now: u64, stamp: fn(&T) -> u64) -> Result<()>
where
    T: std::fmt::Debug + iceoryx2::prelude::ZeroCopySend + Copy + serde::Serialize + 'static,
{
    let mut result = Ok(());
    sub.drain(|m| {
        if result.is_ok() {
            result = rec.write(topic, now, stamp(&m), &m);
        }
    })?;
    result
}

/// `teleopd record`: every stream to `path` until stopped, then the MCAP
/// summary is written.
pub fn run_record(config: &Config, stop: Arc<AtomicBool>, path: &Path) -> Result<()> {
    let t = Transport::new("record", &config.run.ipc_namespace)?;
    let glove = t.subscriber::<GloveSample>(services::GLOVE)?;
    let intent_tx = t.subscriber::<Intent>(services::INTENT_TX)?;
    let intent_rx = t.subscriber::<Intent>(services::INTENT_RX)?;
    let command = t.subscriber::<HandCommand>(services::HAND_COMMAND)?;
    let state_tx = t.subscriber::<HandState>(services::HAND_STATE_TX)?;
    let state_rx = t.subscriber::<HandState>(services::HAND_STATE_RX)?;
    let plant = match config.slave.plant.as_str() {
        "external" => Some(t.subscriber::<HandState>(services::PLANT_STATE)?),
        _ => None,
    };
    let stats = t.subscriber::<StageStats>(services::STAGE_STATS)?;
    let feedback = t.subscriber::<HapticFeedback>(services::FEEDBACK)?;
    let mut vitals = VitalsPub::new(&t, Stage::Record)?;
    let mut rec = Recorder::create(path)?;
    rec.write_metadata("telehand.calibration", config.master.calibration_metadata()?)?;
    rec.attach_hand_scene(crate::foxglove::HandScene::from_config(config)?)?;
    // 200 Hz: the 64-sample buffers hold 320 ms of the fastest stream (333 Hz commands).
    let mut rate = RateLoop::new(200.0);
    while !stop.load(Ordering::Relaxed) {
        rate.wait();
        let now = now_ns();
        let mut step = || -> Result<()> {
            record_queued(&glove, &mut rec, services::GLOVE, now, |m| m.header.stamp_ns)?;
            record_queued(&intent_tx, &mut rec, services::INTENT_TX, now, |m| m.header.stamp_ns)?;
            record_queued(&intent_rx, &mut rec, services::INTENT_RX, now, |m| m.header.stamp_ns)?;
            record_queued(&command, &mut rec, services::HAND_COMMAND, now, |m| m.header.stamp_ns)?;
            record_queued(&state_tx, &mut rec, services::HAND_STATE_TX, now, |m| m.header.stamp_ns)?;
            record_queued(&state_rx, &mut rec, services::HAND_STATE_RX, now, |m| m.header.stamp_ns)?;
            if let Some(p) = &plant {
                record_queued(p, &mut rec, services::PLANT_STATE, now, |m| m.header.stamp_ns)?;
            }
            record_queued(&feedback, &mut rec, services::FEEDBACK, now, |m| m.header.stamp_ns)?;
            record_queued(&stats, &mut rec, services::STAGE_STATS, now, |m| m.header.stamp_ns)
        };
        if let Err(e) = step() {
            // Keep what is recorded: finish the file before reporting.
            rec.finish().context("finishing the recording after an error")?;
            return Err(e);
        }
        vitals.vitals.step_took(now_ns() - now);
        vitals.maybe_send(now, &rate, |_| {})?;
    }
    rec.finish()?;
    Ok(())
}

/// `path`, or if it exists `stem.1.ext`, `stem.2.ext`, …: a restarted
/// recorder never overwrites what an earlier one recorded.
pub fn unused_path(path: &Path) -> std::path::PathBuf {
    if !path.exists() {
        return path.to_path_buf();
    }
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let ext = path.extension().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "mcap".into());
    (1..).map(|n| path.with_file_name(format!("{stem}.{n}.{ext}"))).find(|p| !p.exists()).expect("unbounded")
}

/// Installs SIGINT/SIGTERM handlers that set the returned flag.
pub fn stop_flag() -> Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&stop)).context("installing signal handler")?;
    }
    Ok(stop)
}

/// Deadline for a stage run standalone with `--duration`.
pub fn end_after(seconds: f64) -> Option<u64> {
    (seconds > 0.0).then(|| now_ns() + (seconds * 1e9) as u64)
}
