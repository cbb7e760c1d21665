//! The stage processes: each runs its stage's logic on the monotonic clock
//! over iceoryx2, publishes heartbeats and statistics, and exits cleanly
//! when `stop` turns true (SIGINT/SIGTERM).

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, Result};
use telehand_msgs::{
    GloveSample, HandCommand, HandState, HapticFeedback, Header, Heartbeat, Intent, StageStats, services,
};

use crate::clock::{RateLoop, now_ns};
use crate::config::{Config, GloveSourceKind, Stage};
use crate::pipeline::{FeedbackRenderer, GloveInput, LinkStage, MasterStage, SlaveStage};
use crate::recorder::Recorder;
use crate::transport::{Pub, Sub, Transport};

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

/// Heartbeats and statistics of one stage.
pub(crate) struct Vitals {
    stage: Stage,
    heartbeat: Pub<Heartbeat>,
    stats: Pub<StageStats>,
    seq: u64,
    last_ns: u64,
    step_ns_sum: f64,
    step_ns_max: f64,
    steps: u64,
}

impl Vitals {
    pub(crate) fn new(t: &Transport, stage: Stage) -> Result<Self> {
        Ok(Self {
            stage,
            heartbeat: t.publisher(services::HEARTBEAT)?,
            stats: t.publisher(services::STAGE_STATS)?,
            seq: 0,
            last_ns: 0,
            step_ns_sum: 0.0,
            step_ns_max: 0.0,
            steps: 0,
        })
    }

    pub(crate) fn step_took(&mut self, ns: u64) {
        self.step_ns_sum += ns as f64;
        self.step_ns_max = self.step_ns_max.max(ns as f64);
        self.steps += 1;
    }

    /// Every 100 ms: a heartbeat and the statistics `fill` completes.
    pub(crate) fn maybe_send(&mut self, now: u64, rate: &RateLoop, fill: impl FnOnce(&mut StageStats)) -> Result<()> {
        if now < self.last_ns + 100_000_000 {
            return Ok(());
        }
        self.last_ns = now;
        let header = Header { seq: self.seq, stamp_ns: now };
        self.seq += 1;
        self.heartbeat.send(Heartbeat { header, stage: self.stage.id() as u32, pid: std::process::id() })?;
        let mut s = StageStats {
            header,
            iterations: rate.ticks,
            deadline_misses: rate.misses,
            mean_step_ns: if self.steps > 0 { self.step_ns_sum / self.steps as f64 } else { 0.0 },
            max_step_ns: self.step_ns_max,
            stage: self.stage.id() as u32,
            ..StageStats::default()
        };
        fill(&mut s);
        self.stats.send(s)
    }
}

/// A publisher's handshake: (subscribers expected, timeout, stop flag).
type Handshake<'a> = &'a dyn Fn(usize, Duration, &dyn Fn() -> bool) -> Result<()>;

fn handshake_all(config: &Config, stop: &AtomicBool, pubs: &[(Handshake<'_>, &str)]) -> Result<()> {
    let timeout = Duration::from_millis(config.run.handshake_timeout_ms);
    for (f, service) in pubs {
        let n = expected_subscribers(service, &config.run.stages) + bridge_subscribes(service, config) as usize;
        f(n, timeout, &|| stop.load(Ordering::Relaxed))?;
    }
    Ok(())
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

/// `teleopd master`.
pub fn run_master(config: &Config, stop: Arc<AtomicBool>, end_ns: Option<u64>) -> Result<()> {
    crate::clock::precise_timers();
    let t = Transport::new("master", &config.run.ipc_namespace)?;
    let states = t.subscriber::<HandState>(services::HAND_STATE_RX)?;
    let glove_pub = t.publisher::<GloveSample>(services::GLOVE)?;
    let intent_pub = t.publisher::<Intent>(services::INTENT_TX)?;
    let feedback_pub = t.publisher::<HapticFeedback>(services::FEEDBACK)?;
    let wake_link = t.waker("link")?;
    // Woken when the link delivers a hand state, so its arrival time (and
    // the round trip the lookahead comes from) is not rounded up to the
    // next glove tick; the master's own wake-ups carry no latency target,
    // so it never spins.
    let mut woken = t.wake_listener("master", crate::transport::WaitMode::Event)?;
    let mut vitals = Vitals::new(&t, Stage::Master)?;
    handshake_all(
        config,
        &stop,
        &[
            (&|n, d, s| glove_pub.handshake(n, d, s), services::GLOVE),
            (&|n, d, s| intent_pub.handshake(n, d, s), services::INTENT_TX),
            (&|n, d, s| feedback_pub.handshake(n, d, s), services::FEEDBACK),
        ],
    )?;
    let mut feedback =
        FeedbackRenderer::new(config.master.feedback_rate_hz, (config.master.feedback_hold_ms * 1e6) as u64);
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
            Some((socket, to))
        }
    };
    let mut feedback_send_errors = 0u64;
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
    let live = matches!(input, GloveInput::Live(_));
    let mut master = MasterStage::new(config, input)?;
    // A UDP glove's socket wakes the master too: its samples go through the
    // estimator as they arrive, not at the next glove tick.
    let glove_fd = master.input_readable_fd();
    let mut rate = RateLoop::new(config.master.glove_rate_hz);
    while !stop.load(Ordering::Relaxed) && end_ns.is_none_or(|e| now_ns() < e) {
        let (_, glove_ready) = woken.wait_until_or_readable(rate.next_ns(), glove_fd);
        let arrived = now_ns();
        states.drain(|s| {
            master.on_hand_state(&s, arrived);
            feedback.on_state(&s, arrived);
        })?;
        // Haptic feedback, when due, after the intent on a glove tick (the
        // control path first), else at once.
        let mut render_feedback = |now: u64| -> Result<()> {
            if let Some(f) = feedback.render(now) {
                if let Some((socket, to)) = &feedback_udp {
                    // Never blocks; a full socket buffer or an absent listener
                    // loses this one datagram, the next comes a period later.
                    if socket.send_to(&telehand_glove::encode_feedback(&f), to).is_err() {
                        feedback_send_errors += 1;
                    }
                }
                feedback_pub.send(f)?;
            }
            Ok(())
        };
        let ticked = rate.take_tick(arrived).is_some();
        if !ticked && !glove_ready {
            render_feedback(arrived)?;
            continue;
        }
        let now = now_ns();
        // The intent leaves first (and wakes the link); the glove sample
        // (for the recorder) can wait. Hand states are read as they arrive.
        // A live glove may have queued several samples since the last tick
        // (its clock is not ours): each goes through the estimator, in order.
        // One that has gone silent gives none, and no intent leaves.
        loop {
            let tick = master.tick(now)?;
            let Some((glove, intent)) = tick else { break };
            if let Some(i) = intent {
                intent_pub.send(i)?;
                wake_link.wake();
            }
            glove_pub.send(glove)?;
            if !live {
                break;
            }
        }
        render_feedback(now)?;
        vitals.step_took(now_ns() - now);
        // The figures (sorts and sums over the windows) are computed only
        // when the statistics go out, every 100 ms, not on every tick.
        vitals.maybe_send(now, &rate, |s| {
            s.error_rms_rad = master.prediction_error.rms();
            s.tracking_rms_rad = master.tracking_error.rms();
            s.lookahead = master.current_lookahead as u32;
            s.response_lag_ms = master.response_lag_ns.map_or(f64::NAN, |l| l * 1e-6);
            s.rejected = master.rejected;
            s.latency_p50_ms = master.round_trip_ms.percentile(50.0);
            s.latency_p99_ms = master.round_trip_ms.percentile(99.0);
            (s.feedback_rendered, s.feedback_zeroed, s.feedback_peak) =
                (feedback.rendered, feedback.zeroed, feedback.peak);
            let drops = master.input_drops();
            (s.input_malformed, s.input_stale, s.input_out_of_order) =
                (drops.malformed, drops.stale, drops.out_of_order);
        })?;
    }
    if feedback_send_errors > 0 {
        tracing::warn!("master: {feedback_send_errors} feedback datagrams could not be sent");
    }
    Ok(())
}

/// `teleopd link`.
pub fn run_link(config: &Config, stop: Arc<AtomicBool>, end_ns: Option<u64>) -> Result<()> {
    if config.dds.transport == crate::bridge::HopTransport::Dds {
        return crate::bridge::run_link_dds(config, stop, end_ns);
    }
    crate::clock::precise_timers();
    let t = Transport::new("link", &config.run.ipc_namespace)?;
    let intents_in = t.subscriber::<Intent>(services::INTENT_TX)?;
    let states_in = t.subscriber::<HandState>(services::HAND_STATE_TX)?;
    let intents_out = t.publisher::<Intent>(services::INTENT_RX)?;
    let states_out = t.publisher::<HandState>(services::HAND_STATE_RX)?;
    let wake_slave = t.waker("slave")?;
    let wake_master = t.waker("master")?;
    let mut woken = t.wake_listener("link", config.run.wait)?;
    let mut vitals = Vitals::new(&t, Stage::Link)?;
    handshake_all(
        config,
        &stop,
        &[
            (&|n, d, s| intents_out.handshake(n, d, s), services::INTENT_RX),
            (&|n, d, s| states_out.handshake(n, d, s), services::HAND_STATE_RX),
        ],
    )?;
    let mut link = LinkStage::new(&config.link.to_robot, &config.link.to_operator, config.run.seed)?;
    // Event-driven: woken when the master or the slave sends (its
    // `WakeListener`), and timed to the next delivery the channel model
    // schedules; the 2 kHz tick is a fallback poll and the statistics' cadence.
    let mut rate = RateLoop::new(2000.0);
    let mut out_i = Vec::new();
    let mut out_s = Vec::new();
    while !stop.load(Ordering::Relaxed) && end_ns.is_none_or(|e| now_ns() < e) {
        woken.wait_until(rate.next_ns().min(link.next_delivery().unwrap_or(u64::MAX)));
        let now = now_ns();
        intents_in.drain(|i| link.push_intent(i, now))?;
        states_in.drain(|s| link.push_state(s, now))?;
        link.pop(now, |i| out_i.push(i), |s| out_s.push(s));
        if !out_i.is_empty() {
            for i in out_i.drain(..) {
                intents_out.send(i)?;
            }
            wake_slave.wake();
        }
        if !out_s.is_empty() {
            for s in out_s.drain(..) {
                states_out.send(s)?;
            }
            wake_master.wake();
        }
        if rate.take_tick(now).is_some() {
            vitals.step_took(now_ns() - now);
            vitals.maybe_send(now, &rate, |s| {
                s.latency_p50_ms = link.intent_delay_ms.percentile(50.0);
                s.latency_p99_ms = link.intent_delay_ms.percentile(99.0);
                s.rejected = link.corrupted_dropped;
            })?;
        }
    }
    Ok(())
}

/// `teleopd slave`.
pub fn run_slave(config: &Config, stop: Arc<AtomicBool>, end_ns: Option<u64>) -> Result<()> {
    crate::clock::precise_timers();
    let t = Transport::new("slave", &config.run.ipc_namespace)?;
    let intents = t.subscriber::<Intent>(services::INTENT_RX)?;
    let plant_states = match config.slave.plant.as_str() {
        "external" => Some(t.subscriber::<HandState>(services::PLANT_STATE)?),
        _ => None,
    };
    let command_pub = t.publisher::<HandCommand>(services::HAND_COMMAND)?;
    let state_pub = t.publisher::<HandState>(services::HAND_STATE_TX)?;
    let wake_link = t.waker("link")?;
    let mut woken = t.wake_listener("slave", config.run.wait)?;
    let mut vitals = Vitals::new(&t, Stage::Slave)?;
    handshake_all(
        config,
        &stop,
        &[
            (&|n, d, s| command_pub.handshake(n, d, s), services::HAND_COMMAND),
            (&|n, d, s| state_pub.handshake(n, d, s), services::HAND_STATE_TX),
        ],
    )?;
    let mut slave = SlaveStage::new(config)?;
    let mut ros_inputs = crate::bridge::RobotInputs::from_config(config)?;
    let mut rate = RateLoop::new(config.slave.plant_hz);
    let command_every = (config.slave.plant_hz / config.slave.impedance_hz).round().max(1.0) as u64;
    while !stop.load(Ordering::Relaxed) && end_ns.is_none_or(|e| now_ns() < e) {
        // Woken as soon as the link delivers an intent (applied at once, so
        // its latency is the hops', not the 1 kHz period's), else at the tick.
        woken.wait_until(rate.next_ns());
        let now = now_ns();
        intents.drain(|i| {
            slave.on_intent(&i, now);
        })?;
        if rate.take_tick(now).is_none() {
            continue;
        }
        if let Some(p) = &plant_states {
            p.drain(|s| {
                slave.on_plant_state(&s, now);
            })?;
        }
        let (command, state) = slave.tick(now)?;
        if command.header.seq % command_every == 0 {
            command_pub.send(command)?;
        }
        if let Some(mut s) = state {
            if let Some(r) = ros_inputs.as_mut() {
                r.poll();
                r.apply(&mut s);
            }
            state_pub.send(s)?;
            wake_link.wake();
        }
        vitals.step_took(now_ns() - now);
        vitals.maybe_send(now, &rate, |s| {
            s.latency_p50_ms = slave.latency_ms.percentile(50.0);
            s.latency_p99_ms = slave.latency_ms.percentile(99.0);
            s.error_rms_rad = slave.goal_error.rms();
            s.rejected = slave.rejected + slave.plant_rejected;
            s.response_lag_ms = slave.response_lag.lag_ns() * 1e-6;
            s.goal_lookahead_ms = slave.goal_lookahead_ns() as f64 * 1e-6;
            if let Some((joint, rad)) = slave.start_blocked {
                s.start_blocked_joint = joint as u32 + 1;
                s.start_blocked_rad = rad;
            }
        })?;
    }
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
    let mut vitals = Vitals::new(&t, Stage::Record)?;
    let mut rec = Recorder::create(path)?;
    rec.write_metadata("telehand.calibration", config.calibration_metadata()?)?;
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
        vitals.step_took(now_ns() - now);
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
