//! The one way a stage runs: a [`Stage`] (logic only: inputs in, a tick
//! when its deadline comes, outputs out) driven by a [`Runner`] on a
//! [`Clock`] through [`Ports`].
//!
//! - The processes (`teleopd master | link | slave`) run one stage each on
//!   the monotonic clock with [`IpcPorts`] (iceoryx2: the start-up
//!   handshake, wake-ups of the stage a message is for, waiting on the
//!   stage's own wake-up listener), see [`run_process`].
//! - `teleopd sim`, `teleopd replay` and `teleopd eval` run the three in one
//!   thread on a [`SimulatedClock`] with the in-memory [`Bus`]
//!   ([`crate::lockstep`]).
//! - With `dds.transport = "dds"` the link's ports are DDS on one side
//!   (`bridge::run_link_dds`).
//!
//! Heartbeats and statistics ([`Vitals`]), the glove schedule, the link's
//! deliveries, the slave's plant ticks and its command decimation exist
//! once, here, whatever the clock and the ports.
//!
//! ```
//! use teleopd::config::Config;
//! use teleopd::pipeline::GloveInput;
//! use teleopd::runner::{Bus, Clock, MasterTask, Runner, SimulatedClock};
//!
//! // The master alone for 50 ms of simulated time: one glove sample (and
//! // one intent) per 10 ms glove period, each stamped on the glove's grid.
//! let config = Config::default();
//! let clock = SimulatedClock::starting_at(1_000_000_000);
//! let master = MasterTask::new(&config.master, config.run.seed, GloveInput::Synthetic, clock.now()).unwrap();
//! let mut runner = Runner::new(master, 0);
//! let mut bus = Bus::new();
//! for _ in 0..50 {
//!     runner.turn(&clock, &mut bus.port_of(runner.role())).unwrap();
//!     clock.advance(1_000_000);
//! }
//! let gloves: Vec<u64> = bus.sent().iter().filter_map(|m| m.msg.as_glove()).map(|g| g.header.stamp_ns).collect();
//! assert_eq!(gloves, [1_000_000_000, 1_010_000_000, 1_020_000_000, 1_030_000_000, 1_040_000_000]);
//! ```

mod ipc;
mod link_task;
mod master_task;
mod memory;
mod msg;
mod slave_task;
mod vitals;

use std::cell::Cell;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::Result;
use telehand_msgs::StageStats;

pub use ipc::{IpcPorts, OutPort};
pub use link_task::LinkTask;
pub use master_task::MasterTask;
pub use memory::{Bus, BusPort, Recorded};
pub use msg::{Msg, Outbox};
pub use slave_task::{CommandDecimation, SlaveTask};
pub use vitals::Vitals;

use crate::config::Stage as Role;

/// The pipeline stage that reads `service` and is woken by each message on
/// it: the link reads what the master and the slave send, the slave the
/// link's intents, the master the link's hand states. (The recorder and
/// the bridge read everything at their own pace and are never woken.)
pub fn reader_of(service: &str) -> Option<Role> {
    use telehand_msgs::services;
    match service {
        services::INTENT_TX | services::HAND_STATE_TX => Some(Role::Link),
        services::INTENT_RX => Some(Role::Slave),
        services::HAND_STATE_RX => Some(Role::Master),
        _ => None,
    }
}

/// A source of time in ns: the monotonic clock of the processes or the
/// simulated clock of one thread.
pub trait Clock {
    /// Now (ns).
    fn now(&self) -> u64;
}

/// CLOCK_MONOTONIC ([`crate::clock::now_ns`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct MonotonicClock;

impl Clock for MonotonicClock {
    fn now(&self) -> u64 {
        crate::clock::now_ns()
    }
}

/// Simulated time, advanced only by its owner: runs on it are
/// deterministic, and the stages' step times read zero.
#[derive(Debug)]
pub struct SimulatedClock(Cell<u64>);

impl SimulatedClock {
    /// A clock reading `start_ns`.
    pub fn starting_at(start_ns: u64) -> Self {
        Self(Cell::new(start_ns))
    }

    /// Moves time on by `ns`.
    pub fn advance(&self, ns: u64) {
        self.0.set(self.0.get() + ns);
    }
}

impl Clock for SimulatedClock {
    fn now(&self) -> u64 {
        self.0.get()
    }
}

/// A stage's logic as the runner sees it. A stage reads no clock and
/// touches no transport: time comes as an argument, messages come in
/// through [`on_input`](Self::on_input) and go out through the
/// [`Outbox`] of [`tick`](Self::tick), which the runner calls whenever
/// [`next_deadline`](Self::next_deadline) has come.
pub trait Stage {
    /// Which stage this is (heartbeats, statistics, its wake-up service).
    fn role(&self) -> Role;

    /// A message arrived on `service` at `at` (ns).
    fn on_input(&mut self, service: &'static str, msg: &Msg, at: u64);

    /// A descriptor the stage waits on ([`Self::readable_fd`]) became
    /// readable at `at`.
    fn on_readable(&mut self, _at: u64) {}

    /// The stage's own descriptor for its ports to wait on beside their
    /// wake-ups (a UDP glove's socket), if any.
    fn readable_fd(&self) -> Option<std::os::fd::RawFd> {
        None
    }

    /// When [`tick`](Self::tick) is next due (ns); `None`: only an input
    /// makes it due.
    fn next_deadline(&self) -> Option<u64>;

    /// Does what is due at `now`, putting what it sends into `out`.
    /// Returns whether it took a step of its own loop (a glove period, a
    /// delivery, a plant tick): those are what the step times in its
    /// statistics count.
    fn tick(&mut self, now: u64, out: &mut Outbox) -> Result<bool>;

    /// The stage's own figures in its statistics (the runner has filled
    /// the header, the stage id and the step times).
    fn fill_stats(&mut self, stats: &mut StageStats);

    /// Whether the stage has nothing more to do (a recorded input ran out).
    fn is_finished(&self) -> bool {
        false
    }
}

/// Where a stage's messages come from and go to: iceoryx2 ([`IpcPorts`]),
/// the in-memory bus of the simulated clock ([`BusPort`]), DDS.
pub trait Ports {
    /// Blocks until an input may have arrived or `deadline_ns` (on the
    /// monotonic clock) has come. The in-memory bus returns at once.
    fn wait_until(&mut self, deadline_ns: u64);

    /// Hands every message that arrived to `f` with the time it arrived
    /// (iceoryx2: `now`, when it is taken; the bus: when it was sent).
    /// Returns whether the stage's own descriptor was readable.
    fn receive(&mut self, now: u64, f: &mut dyn FnMut(&'static str, &Msg, u64)) -> Result<bool>;

    /// Sends what `out` holds, in order, each message waking the stage it
    /// is for (once per call); `out` is left empty.
    fn send(&mut self, out: &mut Outbox) -> Result<()>;

    /// Sends a heartbeat and the statistics.
    fn send_vitals(&mut self, heartbeat: telehand_msgs::Heartbeat, stats: StageStats) -> Result<()>;
}

/// One stage with its heartbeat and statistics.
pub struct Runner<S: Stage> {
    stage: S,
    vitals: Vitals,
    out: Outbox,
}

impl<S: Stage> Runner<S> {
    /// Runs `stage`, announcing process `pid` in its heartbeats.
    pub fn new(stage: S, pid: u32) -> Self {
        let vitals = Vitals::new(stage.role(), pid);
        Self { stage, vitals, out: Outbox::default() }
    }

    /// The stage.
    pub fn stage(&self) -> &S {
        &self.stage
    }

    /// The stage, to read its figures.
    pub fn stage_mut(&mut self) -> &mut S {
        &mut self.stage
    }

    /// Which stage it runs.
    pub fn role(&self) -> Role {
        self.stage.role()
    }

    /// When the runner next has something to do: the stage's deadline or
    /// the next heartbeat.
    pub fn next_wake(&self) -> u64 {
        self.stage.next_deadline().unwrap_or(u64::MAX).min(self.vitals.next_ns())
    }

    /// One turn at the clock's now: every arrived input to the stage, its
    /// tick if due (what it sends goes out at once), and the heartbeat
    /// and statistics when due.
    pub fn turn(&mut self, clock: &impl Clock, ports: &mut impl Ports) -> Result<()> {
        let now = clock.now();
        let stage = &mut self.stage;
        if ports.receive(now, &mut |service, msg, at| stage.on_input(service, msg, at))? {
            stage.on_readable(now);
        }
        if stage.next_deadline().is_some_and(|d| d <= now) {
            let stepped = stage.tick(now, &mut self.out)?;
            ports.send(&mut self.out)?;
            if stepped {
                self.vitals.step_took(clock.now().saturating_sub(now));
            }
        }
        if let Some((heartbeat, mut stats)) = self.vitals.due(now) {
            self.stage.fill_stats(&mut stats);
            ports.send_vitals(heartbeat, stats)?;
        }
        Ok(())
    }
}

/// A stage process: runs `stage` on the monotonic clock over `ports` until
/// `stop` (SIGINT/SIGTERM) or `end_ns`, waiting in the ports between
/// turns. Returns the stage.
pub fn run_process<S: Stage>(stage: S, ports: &mut impl Ports, stop: &AtomicBool, end_ns: Option<u64>) -> Result<S> {
    let clock = MonotonicClock;
    let mut runner = Runner::new(stage, std::process::id());
    while !stop.load(Ordering::Relaxed) && end_ns.is_none_or(|e| clock.now() < e) {
        ports.wait_until(runner.next_wake().min(end_ns.unwrap_or(u64::MAX)));
        runner.turn(&clock, ports)?;
    }
    Ok(runner.stage)
}
