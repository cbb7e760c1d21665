//! [`Ports`] in memory, for stages that share one thread and a simulated
//! clock: a message reaches the stage that reads it ([`reader_of`]) at
//! that stage's next turn, arriving at the time it was sent (no transport
//! delay: the link stage is the network).

use std::collections::VecDeque;

use anyhow::Result;
use telehand_msgs::{Heartbeat, StageStats};

use super::{Msg, Outbox, Ports, Role, reader_of};

/// A message that left a stage: when, on which service.
#[derive(Clone, Copy, Debug)]
pub struct Recorded {
    /// When it was sent (ns).
    pub at: u64,
    /// Its service.
    pub service: &'static str,
    /// The message.
    pub msg: Msg,
}

/// The pipeline's streams in one thread: a queue per reading stage, and
/// the log of everything sent (for the recorder and observers) until
/// [`take_sent`](Self::take_sent) empties it.
#[derive(Debug, Default)]
pub struct Bus {
    queues: Vec<(Role, VecDeque<Recorded>)>,
    sent: Vec<Recorded>,
}

impl Bus {
    /// An empty bus.
    pub fn new() -> Self {
        Self::default()
    }

    /// The ports of stage `role` on this bus, for one turn at `now`.
    pub fn port_of(&mut self, role: Role) -> BusPort<'_> {
        BusPort { bus: self, role, now: None }
    }

    /// What was sent since the last [`take_sent`](Self::take_sent), in order.
    pub fn sent(&self) -> &[Recorded] {
        &self.sent
    }

    /// Hands what was sent since the last call to `f`, in order, and
    /// forgets it.
    pub fn take_sent(&mut self, mut f: impl FnMut(&Recorded) -> Result<()>) -> Result<()> {
        let r = self.sent.iter().try_for_each(&mut f);
        self.sent.clear();
        r
    }

    /// Hands `r`, sent from outside the bus's stages (an external plant),
    /// to stage `to` at its next turn, and logs it like what the stages send.
    pub fn deliver(&mut self, to: Role, r: Recorded) {
        self.queue(to).push_back(r);
        self.sent.push(r);
    }

    fn queue(&mut self, role: Role) -> &mut VecDeque<Recorded> {
        let i = match self.queues.iter().position(|q| q.0 == role) {
            Some(i) => i,
            None => {
                self.queues.push((role, VecDeque::with_capacity(64)));
                self.queues.len() - 1
            }
        };
        &mut self.queues[i].1
    }
}

/// One stage's view of the [`Bus`]; heartbeats and statistics are dropped
/// (no supervisor watches a simulated run).
pub struct BusPort<'a> {
    bus: &'a mut Bus,
    role: Role,
    now: Option<u64>,
}

impl Ports for BusPort<'_> {
    fn wait_until(&mut self, _deadline_ns: u64) {}

    fn receive(&mut self, now: u64, f: &mut dyn FnMut(&'static str, &Msg, u64)) -> Result<bool> {
        self.now = Some(now);
        let queue = self.bus.queue(self.role);
        while let Some(r) = queue.pop_front() {
            f(r.service, &r.msg, r.at);
        }
        Ok(false)
    }

    fn send(&mut self, out: &mut Outbox) -> Result<()> {
        let at = self.now.unwrap_or(0);
        for &(service, msg) in out.items() {
            let r = Recorded { at, service, msg };
            if let Some(reader) = reader_of(service) {
                self.bus.queue(reader).push_back(r);
            }
            self.bus.sent.push(r);
        }
        out.clear();
        Ok(())
    }

    fn send_vitals(&mut self, _heartbeat: Heartbeat, _stats: StageStats) -> Result<()> {
        Ok(())
    }
}
