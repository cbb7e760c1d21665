//! The whole pipeline in one thread on a simulated clock: the same stage
//! logic the processes run, stepped in a fixed order every plant period.
//! With the same seed and glove input it is deterministic bit for bit,
//! which is what `teleopd replay` and the determinism test rely on.

use std::path::Path;

use anyhow::Result;
use telehand_msgs::{GloveSample, HandState, Intent, services};

use crate::config::Config;
use crate::pipeline::{GloveInput, LinkStage, MasterStage, SlaveStage};
use crate::recorder::Recorder;
use crate::report::Summary;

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
    let mut master = MasterStage::new(config, input)?;
    let mut link = LinkStage::new(&config.link.to_robot, &config.link.to_operator, config.run.seed)?;
    let mut slave = SlaveStage::new(config)?;
    let mut recorder = record.map(Recorder::create).transpose()?;
    if let Some(r) = recorder.as_mut() {
        r.write_metadata("telehand.calibration", config.calibration_metadata()?)?;
        r.attach_hand_scene(crate::foxglove::HandScene::from_config(config)?)?;
    }

    let t0: u64 = 1_000_000_000;
    let plant_ns = (1e9 / config.slave.plant_hz).round() as u64;
    let glove_ns = (1e9 / config.master.glove_rate_hz).round() as u64;
    let end = t0.saturating_add((duration_s * 1e9) as u64);
    let mut next_glove = t0;
    let mut now = t0;
    let mut intents_rx = Vec::new();
    let mut states_rx = Vec::new();
    while now < end {
        if now >= next_glove {
            next_glove += glove_ns;
            match master.tick(now)? {
                Some((glove, intent)) => {
                    observe(Event::Glove(&glove));
                    if let Some(r) = recorder.as_mut() {
                        r.write(services::GLOVE, now, glove.header.stamp_ns, &glove)?;
                    }
                    if let Some(intent) = intent {
                        link.push_intent(intent, now);
                        if let Some(r) = recorder.as_mut() {
                            r.write(services::INTENT_TX, now, intent.header.stamp_ns, &intent)?;
                        }
                    }
                }
                None if master.is_finished() => break,
                None => {}
            }
        }
        link.pop(now, |i| intents_rx.push(i), |s| states_rx.push(s));
        for i in intents_rx.drain(..) {
            observe(Event::IntentArrived(&i));
            slave.on_intent(&i, now);
            if let Some(r) = recorder.as_mut() {
                r.write(services::INTENT_RX, now, i.header.stamp_ns, &i)?;
            }
        }
        for s in states_rx.drain(..) {
            master.on_hand_state(&s, now);
            if let Some(r) = recorder.as_mut() {
                r.write(services::HAND_STATE_RX, now, s.header.stamp_ns, &s)?;
            }
        }
        let (command, state) = slave.tick(now)?;
        if let Some(r) = recorder.as_mut()
            && command.header.seq % 3 == 0
        {
            r.write(services::HAND_COMMAND, now, command.header.stamp_ns, &command)?;
        }
        if let Some(state) = state {
            observe(Event::HandState(&state));
            link.push_state(state, now);
            if let Some(r) = recorder.as_mut() {
                r.write(services::HAND_STATE_TX, now, state.header.stamp_ns, &state)?;
            }
        }
        now += plant_ns;
    }
    if let Some(r) = recorder {
        r.finish()?;
    }
    Ok(Summary::from_stages(&mut master, &link, &mut slave, (now - t0) as f64 * 1e-9))
}
