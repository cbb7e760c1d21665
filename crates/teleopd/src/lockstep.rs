//! The whole pipeline in one thread on a simulated clock: the master, link
//! and slave [`runner`](crate::runner) stages the processes run, each
//! given a turn in that order every plant period over the in-memory
//! [`Bus`]. With the same seed and glove input it is deterministic bit for
//! bit, which is what `teleopd replay` and the determinism test rely on.

use std::path::Path;

use anyhow::Result;
use telehand_msgs::{GloveSample, HandState, Intent, services};

use crate::config::Config;
use crate::pipeline::{GloveInput, LinkStage};
use crate::recorder::Recorder;
use crate::report::Summary;
use crate::runner::{Bus, Clock, LinkTask, MasterTask, Msg, Recorded, Runner, SimulatedClock, SlaveTask, Stage};

/// What happened at one instant of a simulated run, for callers that score
/// it (`teleopd eval`); times are the simulated clock's (ns).
#[derive(Clone, Copy, Debug)]
pub enum Event<'a> {
    /// A glove sample the master read.
    Glove(&'a GloveSample),
    /// An intent the slave received (applied or not).
    IntentArrived(&'a Intent),
    /// A hand state the slave published (before the link).
    HandState(&'a HandState),
}

/// Simulated time starts here (ns).
pub const START_NS: u64 = 1_000_000_000;

/// Runs `duration_s` of simulated time (or until a recorded input ends),
/// recording to `record` if given. Simulated time starts at 1 s.
pub fn run(config: &Config, input: GloveInput, duration_s: f64, record: Option<&Path>) -> Result<Summary> {
    run_observed(config, input, duration_s, record, |_| {})
}

/// [`run`], telling `observe` of every glove sample, arriving intent and
/// published hand state.
pub fn run_observed(
    config: &Config,
    input: GloveInput,
    duration_s: f64,
    record: Option<&Path>,
    mut observe: impl FnMut(Event<'_>),
) -> Result<Summary> {
    let t0 = START_NS;
    let clock = SimulatedClock::starting_at(t0);
    let mut master = Runner::new(MasterTask::new(config, input, t0)?, 0);
    let link = LinkStage::new(&config.link.to_robot, &config.link.to_operator, config.run.seed)?;
    let mut link = Runner::new(LinkTask::new(link), 0);
    let mut slave = Runner::new(SlaveTask::new(config, t0)?, 0);
    let mut recorder = record.map(Recorder::create).transpose()?;
    if let Some(r) = recorder.as_mut() {
        r.write_metadata("telehand.calibration", config.calibration_metadata()?)?;
        r.attach_hand_scene(crate::foxglove::HandScene::from_config(config)?)?;
    }
    // Every message sent, to the observer and the recording.
    let mut tap = |m: &Recorded| -> Result<()> {
        match (&m.msg, m.service) {
            (Msg::Glove(g), _) => observe(Event::Glove(g)),
            (Msg::Intent(i), services::INTENT_RX) => observe(Event::IntentArrived(i)),
            (Msg::HandState(h), services::HAND_STATE_TX) => observe(Event::HandState(h)),
            _ => {}
        }
        if let Some(r) = recorder.as_mut() {
            write(r, m)?;
        }
        Ok(())
    };

    // One turn of each stage per plant period: the master's intents reach
    // the link and the link's deliveries the slave in the same period, the
    // slave's hand states the link in the next (sent at this one's time).
    let step_ns = (1e9 / config.slave.plant_hz).round() as u64;
    let end = t0.saturating_add((duration_s * 1e9) as u64);
    let mut bus = Bus::new();
    while clock.now() < end {
        master.turn(&clock, &mut bus.port_of(master.role()))?;
        if master.stage().is_finished() {
            break;
        }
        link.turn(&clock, &mut bus.port_of(link.role()))?;
        slave.turn(&clock, &mut bus.port_of(slave.role()))?;
        bus.take_sent(&mut tap)?;
        clock.advance(step_ns);
    }
    bus.take_sent(&mut tap)?;
    if let Some(r) = recorder {
        r.finish()?;
    }
    let seconds = (clock.now() - t0) as f64 * 1e-9;
    let (master, link, slave) = (master.stage_mut(), link.stage_mut(), slave.stage_mut());
    Ok(Summary::from_stages(master.master_mut(), link.link(), slave.slave_mut(), seconds))
}

/// Writes one sent message to the recording, logged at its send time.
fn write(r: &mut Recorder, m: &Recorded) -> Result<()> {
    let stamp = m.msg.stamp_ns();
    match &m.msg {
        Msg::Glove(x) => r.write(m.service, m.at, stamp, x),
        Msg::Intent(x) => r.write(m.service, m.at, stamp, x),
        Msg::Command(x) => r.write(m.service, m.at, stamp, x),
        Msg::HandState(x) => r.write(m.service, m.at, stamp, x),
        Msg::Feedback(x) => r.write(m.service, m.at, stamp, x),
    }
}
