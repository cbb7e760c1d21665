//! The whole pipeline in one thread on a simulated clock: the master, link
//! and slave [`runner`](crate::runner) stages the processes run, each
//! given a turn in that order every plant period over the in-memory
//! [`Bus`]. With the same seed and glove input it is deterministic bit for
//! bit, which is what `teleopd replay` and the determinism test rely on.

use std::path::Path;

use anyhow::Result;
use telehand_msgs::{GloveSample, HandState, Intent, services};

use crate::config::{Config, Stage as Role};
use crate::pipeline::{GloveInput, LinkStage, SlaveStage};
use crate::recorder::Recorder;
use crate::report::Summary;
use crate::runner::{Bus, Clock, LinkTask, MasterTask, Msg, Recorded, Runner, SimulatedClock, SlaveTask, Stage as _};

/// What happened at one instant of a simulated run, for callers that score
/// it (`teleopd eval`); times are the simulated clock's (ns).
#[derive(Clone, Copy, Debug)]
pub enum Event<'a> {
    /// A glove sample the master read.
    Glove(&'a GloveSample),
    /// An intent the slave received (applied or not), and when (ns, the
    /// simulated clock).
    IntentArrived(&'a Intent, u64),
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
    let mut run = Lockstep::new(config, input)?;
    let mut recorder = record.map(Recorder::create).transpose()?;
    if let Some(r) = recorder.as_mut() {
        r.write_metadata("telehand.calibration", config.master.calibration_metadata()?)?;
        r.attach_hand_scene(crate::foxglove::HandScene::from_config(config)?)?;
    }
    // Every message sent, to the observer and the recording.
    let mut tap = |m: &Recorded| -> Result<()> {
        match (&m.msg, m.service) {
            (Msg::Glove(g), _) => observe(Event::Glove(g)),
            (Msg::Intent(i), services::INTENT_RX) => observe(Event::IntentArrived(i, m.at)),
            (Msg::HandState(h), services::HAND_STATE_TX) => observe(Event::HandState(h)),
            _ => {}
        }
        if let Some(r) = recorder.as_mut() {
            write(r, m)?;
        }
        Ok(())
    };
    let end = START_NS.saturating_add((duration_s * 1e9) as u64);
    while run.now() < end && run.step(&mut tap)? {}
    if let Some(r) = recorder {
        r.finish()?;
    }
    Ok(run.summary())
}

/// The master, link and slave on one [`SimulatedClock`] over one [`Bus`],
/// one plant period at a time: what [`run`] drives, and what the Python
/// bindings drive with MuJoCo as the external plant
/// (`telehand.sim.pipeline.teleoperate`).
pub struct Lockstep {
    clock: SimulatedClock,
    master: Runner<MasterTask>,
    link: Runner<LinkTask>,
    slave: Runner<SlaveTask>,
    bus: Bus,
    step_ns: u64,
}

impl Lockstep {
    /// The three stages of `config` reading `input`, at [`START_NS`].
    pub fn new(config: &Config, input: GloveInput) -> Result<Self> {
        let t0 = START_NS;
        let link = LinkStage::new(&config.link.to_robot, &config.link.to_operator, config.run.seed)?;
        Ok(Self {
            clock: SimulatedClock::starting_at(t0),
            master: Runner::new(MasterTask::new(&config.master, config.run.seed, input, t0)?, 0),
            link: Runner::new(LinkTask::new(link), 0),
            slave: Runner::new(SlaveTask::new(&config.slave, t0)?, 0),
            bus: Bus::new(),
            step_ns: (1e9 / config.slave.plant_hz).round() as u64,
        })
    }

    /// The simulated clock's now (ns).
    pub fn now(&self) -> u64 {
        self.clock.now()
    }

    /// One plant period (1 / `slave.plant_hz`): each stage's turn, master,
    /// link, slave, so the master's intents reach the link and the link's
    /// deliveries the slave in the same period, the slave's hand states the
    /// link in the next (sent at this one's time); hands every message
    /// sent to `tap`, in order, then moves the clock on. Returns false
    /// (the clock not moved) when the master's input has run out.
    pub fn step(&mut self, mut tap: impl FnMut(&Recorded) -> Result<()>) -> Result<bool> {
        let bus = &mut self.bus;
        self.master.turn(&self.clock, &mut bus.port_of(Role::Master))?;
        if self.master.stage().is_finished() {
            bus.take_sent(&mut tap)?;
            return Ok(false);
        }
        self.link.turn(&self.clock, &mut bus.port_of(Role::Link))?;
        self.slave.turn(&self.clock, &mut bus.port_of(Role::Slave))?;
        bus.take_sent(&mut tap)?;
        self.clock.advance(self.step_ns);
        Ok(true)
    }

    /// A message from outside the three stages (an external plant's
    /// measured state on `PLANT_STATE`) for stage `to`, arriving now: it
    /// reaches the stage at its next turn.
    pub fn deliver(&mut self, to: Role, service: &'static str, msg: Msg) {
        self.bus.deliver(to, Recorded { at: self.clock.now(), service, msg });
    }

    /// The slave stage (its goal, its figures).
    pub fn slave(&self) -> &SlaveStage {
        self.slave.stage().slave()
    }

    /// The link stage (its channels' statistics).
    pub fn link(&self) -> &LinkStage {
        self.link.stage().link()
    }

    /// The run's figures so far, as `teleopd sim` reports them.
    pub fn summary(&mut self) -> Summary {
        let seconds = (self.clock.now() - START_NS) as f64 * 1e-9;
        let (master, link, slave) = (self.master.stage_mut(), self.link.stage(), self.slave.stage_mut());
        Summary::from_stages(master.master_mut(), link.link(), slave.slave_mut(), seconds)
    }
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

#[cfg(test)]
mod tests {
    use telehand_msgs::{HandCommand, HandMode, HandState};

    use super::*;

    /// With `slave.plant = "external"` the plant is whoever calls
    /// [`Lockstep::deliver`]: here the hand states of a run on the Rust
    /// plant, fed back one plant period later. Until the first arrives the
    /// slave commands nothing (`Idle`, zero torque); from then on it
    /// controls on them (`Track`, torques), and what it reports is what
    /// was delivered.
    #[test]
    fn an_external_plant_is_whoever_delivers_plant_states() {
        let rust = Config::default();
        let mut external = rust.clone();
        external.slave.plant = crate::config::PlantKind::External;
        external.slave.state_rate_hz = external.slave.plant_hz; // a state every tick, as a plant sends
        let mut reference = Lockstep::new(&external, GloveInput::Synthetic).unwrap();
        // The measured states: the Rust plant's, every plant tick.
        let mut rust = rust;
        rust.slave.state_rate_hz = rust.slave.plant_hz;
        let mut plant = Lockstep::new(&rust, GloveInput::Synthetic).unwrap();
        let mut states: Vec<HandState> = Vec::new();
        let mut commands: Vec<HandCommand> = Vec::new();
        let mut reported: Vec<HandState> = Vec::new();
        let mut delivered: Vec<HandState> = Vec::new();
        for tick in 0..600 {
            states.clear();
            plant
                .step(|r| {
                    if let (services::HAND_STATE_TX, Msg::HandState(s)) = (r.service, r.msg) {
                        states.push(s);
                    }
                    Ok(())
                })
                .unwrap();
            reference
                .step(|r| {
                    match (r.service, r.msg) {
                        (services::HAND_COMMAND, Msg::Command(c)) => commands.push(c),
                        (services::HAND_STATE_TX, Msg::HandState(s)) => reported.push(s),
                        _ => {}
                    }
                    Ok(())
                })
                .unwrap();
            if tick >= 100 {
                for s in &states {
                    let mut s = *s;
                    s.header.stamp_ns = reference.now();
                    reference.deliver(Role::Slave, services::PLANT_STATE, Msg::HandState(s));
                    delivered.push(s);
                }
            }
        }
        let before: Vec<&HandCommand> =
            commands.iter().filter(|c| c.header.stamp_ns <= START_NS + 100_000_000).collect();
        assert!(!before.is_empty());
        assert!(before.iter().all(|c| c.mode == HandMode::Idle as u32 && c.tau.iter().all(|&t| t == 0.0)));
        let last = commands.last().unwrap();
        assert_eq!(last.mode, HandMode::Track as u32, "{last:?}");
        assert!(last.tau.iter().any(|&t| t != 0.0));
        // What the slave reports is the measurement delivered for that tick.
        let first = delivered[0].header.stamp_ns;
        let after: Vec<&HandState> = reported.iter().filter(|r| r.header.stamp_ns >= first).collect();
        assert!(after.len() > 400, "{} hand states reported", after.len());
        for r in after {
            let d = delivered.iter().find(|d| d.header.stamp_ns == r.header.stamp_ns).expect("a state for the tick");
            assert_eq!((r.q, r.qd, r.object.position), (d.q, d.qd, d.object.position));
            // (the orientation goes through a rotation matrix and back)
            let dq: f64 = r.object.orientation.iter().zip(d.object.orientation).map(|(a, b)| (a - b).abs()).sum();
            assert!(dq < 1e-12, "orientation {:?} against {:?}", r.object.orientation, d.object.orientation);
        }
    }
}
