//! [`Ports`] over iceoryx2: a stage process's subscribers and publishers,
//! the start-up handshake, waking the stage a message is for, and waiting
//! on the stage's own wake-up listener.

use std::fmt::Debug;
use std::net::{SocketAddr, UdpSocket};
use std::os::fd::RawFd;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use anyhow::Result;
use iceoryx2::prelude::ZeroCopySend;
use telehand_msgs::{GloveSample, HandCommand, HandState, HapticFeedback, Heartbeat, Intent, StageStats, services};

use super::{Msg, Outbox, Ports, Role, reader_of};
use crate::config::Config;
use crate::transport::{Pub, Sub, Transport, WaitMode, WakeListener, Waker};

/// A message type with its [`Msg`] variant.
pub trait Carried: Debug + ZeroCopySend + Copy + 'static {
    /// As a [`Msg`].
    fn into_msg(self) -> Msg;
    /// A subscriber of this type as an input port.
    fn in_port(service: &'static str, sub: Sub<Self>) -> InPort;
    /// A publisher of this type as an output port.
    fn out_port(publisher: Pub<Self>) -> OutPort;
}

macro_rules! carried {
    ($t:ty, $variant:ident, $in:ident) => {
        impl Carried for $t {
            fn into_msg(self) -> Msg {
                Msg::$variant(self)
            }
            fn in_port(service: &'static str, sub: Sub<Self>) -> InPort {
                InPort::$in(service, sub)
            }
            fn out_port(publisher: Pub<Self>) -> OutPort {
                OutPort::$variant(publisher)
            }
        }
    };
}

carried!(GloveSample, Glove, Glove);
carried!(Intent, Intent, Intent);
carried!(HandCommand, Command, Command);
carried!(HandState, HandState, HandState);
carried!(HapticFeedback, Feedback, Feedback);

/// A subscriber, by message type.
pub enum InPort {
    /// Glove samples.
    Glove(&'static str, Sub<GloveSample>),
    /// Intents.
    Intent(&'static str, Sub<Intent>),
    /// Commands.
    Command(&'static str, Sub<HandCommand>),
    /// Hand states.
    HandState(&'static str, Sub<HandState>),
    /// Feedback.
    Feedback(&'static str, Sub<HapticFeedback>),
}

/// Where a message leaves the stage, by message type.
pub enum OutPort {
    /// Glove samples.
    Glove(Pub<GloveSample>),
    /// Intents.
    Intent(Pub<Intent>),
    /// Commands.
    Command(Pub<HandCommand>),
    /// Hand states.
    HandState(Pub<HandState>),
    /// Feedback on iceoryx2.
    Feedback(Pub<HapticFeedback>),
    /// The master's haptic feedback also as a UDP datagram to the glove's
    /// SDK (`master.feedback_udp`): never blocks; a full socket buffer or
    /// an absent listener loses that datagram, the next comes a period
    /// later.
    UdpFeedback {
        /// A non-blocking socket.
        socket: UdpSocket,
        /// The glove SDK's address.
        to: SocketAddr,
        /// Datagrams that could not be sent.
        failures: u64,
    },
}

impl OutPort {
    fn send(&mut self, msg: &Msg) -> Result<()> {
        match (self, msg) {
            (OutPort::Glove(p), Msg::Glove(m)) => p.send(*m),
            (OutPort::Intent(p), Msg::Intent(m)) => p.send(*m),
            (OutPort::Command(p), Msg::Command(m)) => p.send(*m),
            (OutPort::HandState(p), Msg::HandState(m)) => p.send(*m),
            (OutPort::Feedback(p), Msg::Feedback(m)) => p.send(*m),
            (OutPort::UdpFeedback { socket, to, failures }, Msg::Feedback(m)) => {
                if socket.send_to(&telehand_glove::encode_feedback(m), *to).is_err() {
                    *failures += 1;
                }
                Ok(())
            }
            (_, m) => anyhow::bail!("a {m:?} cannot leave on this port"),
        }
    }

    fn handshake(&self, n: usize, timeout: Duration, stop: &AtomicBool) -> Result<()> {
        match self {
            OutPort::Glove(p) => p.handshake(n, timeout, stop),
            OutPort::Intent(p) => p.handshake(n, timeout, stop),
            OutPort::Command(p) => p.handshake(n, timeout, stop),
            OutPort::HandState(p) => p.handshake(n, timeout, stop),
            OutPort::Feedback(p) => p.handshake(n, timeout, stop),
            OutPort::UdpFeedback { .. } => Ok(()),
        }
    }
}

struct Output {
    service: &'static str,
    port: OutPort,
    /// Index into `wakers` of the stage this stream is for.
    wakes: Option<usize>,
}

/// A stage process's iceoryx2 ports, built subscribers first, then
/// publishers, then the wake-ups; [`handshake`](Self::handshake) before
/// the first send.
pub struct IpcPorts {
    inputs: Vec<InPort>,
    outputs: Vec<Output>,
    wakers: Vec<(&'static str, Waker, bool)>,
    listener: Option<WakeListener>,
    mode: WaitMode,
    poll_ns: Option<u64>,
    watched_fd: Option<RawFd>,
    readable: bool,
    vitals: Option<(Pub<Heartbeat>, Pub<StageStats>)>,
    robot_inputs: Option<crate::bridge::RobotInputs>,
    role: Role,
    // Last: the node outlives its ports.
    transport: Transport,
}

impl IpcPorts {
    /// The ports of stage `role` (its node named after it) in the run's
    /// iceoryx2 namespace.
    pub fn new(role: Role, config: &Config) -> Result<Self> {
        Ok(Self {
            inputs: Vec::new(),
            outputs: Vec::new(),
            wakers: Vec::new(),
            listener: None,
            mode: WaitMode::Event,
            poll_ns: None,
            watched_fd: None,
            readable: false,
            vitals: None,
            robot_inputs: None,
            role,
            transport: Transport::new(role.name(), &config.run.ipc_namespace)?,
        })
    }

    /// Subscribes to `service`.
    pub fn input<T: Carried>(mut self, service: &'static str) -> Result<Self> {
        let sub = self.transport.subscriber::<T>(service)?;
        self.inputs.push(T::in_port(service, sub));
        Ok(self)
    }

    /// Publishes on `service`; each send wakes the stage that reads it
    /// ([`reader_of`]: its [`WakeListener`]).
    pub fn output<T: Carried>(mut self, service: &'static str) -> Result<Self> {
        let publisher = self.transport.publisher::<T>(service)?;
        let wakes = match reader_of(service) {
            None => None,
            Some(role) => Some(match self.wakers.iter().position(|w| w.0 == role.name()) {
                Some(i) => i,
                None => {
                    self.wakers.push((role.name(), self.transport.waker(role.name())?, false));
                    self.wakers.len() - 1
                }
            }),
        };
        self.outputs.push(Output { service, port: T::out_port(publisher), wakes });
        Ok(self)
    }

    /// Also sends `service` through `port` (no handshake: not iceoryx2).
    pub fn output_to(mut self, service: &'static str, port: OutPort) -> Self {
        self.outputs.push(Output { service, port, wakes: None });
        self
    }

    /// Waits for inputs on the stage's own wake-up listener, the `mode`
    /// way, at most `poll_ns` at a time if given (the fallback poll for a
    /// stage with no tick of its own: a lost wake-up costs one poll), and
    /// opens the heartbeat and statistics publishers.
    pub fn woken(mut self, mode: WaitMode, poll_ns: Option<u64>) -> Result<Self> {
        self.listener = Some(self.transport.wake_listener(self.role.name(), mode)?);
        (self.mode, self.poll_ns) = (mode, poll_ns);
        self.vitals =
            Some((self.transport.publisher(services::HEARTBEAT)?, self.transport.publisher(services::STAGE_STATS)?));
        Ok(self)
    }

    /// Also ends a wait when `fd` (the stage's own descriptor, e.g. a UDP
    /// glove's socket) is readable; event mode only.
    pub fn watch(mut self, fd: Option<RawFd>) -> Self {
        self.watched_fd = fd;
        self
    }

    /// The robot site's ROS 2 inputs (tracker, real hand joints) replace
    /// the plant's figures in every hand state sent on `HAND_STATE_TX`.
    pub fn with_robot_inputs(mut self, inputs: Option<crate::bridge::RobotInputs>) -> Self {
        self.robot_inputs = inputs;
        self
    }

    /// The start-up handshake: waits until every iceoryx2 publisher sees
    /// the subscribers the configuration implies
    /// ([`crate::stages::expected_subscribers`], and the bridge's), then
    /// connects to them; an error names the stream after
    /// `run.handshake_timeout_ms`.
    pub fn handshake(&self, config: &Config, stop: &AtomicBool) -> Result<()> {
        let timeout = Duration::from_millis(config.run.handshake_timeout_ms);
        for o in &self.outputs {
            let n = crate::stages::expected_subscribers(o.service, &config.run.stages)
                + crate::stages::bridge_subscribes(o.service, config) as usize;
            o.port.handshake(n, timeout, stop)?;
        }
        Ok(())
    }

    /// Datagrams a UDP output could not send.
    pub fn udp_failures(&self) -> u64 {
        self.outputs.iter().map(|o| if let OutPort::UdpFeedback { failures, .. } = o.port { failures } else { 0 }).sum()
    }
}

fn drain<T: Carried>(
    service: &'static str,
    sub: &Sub<T>,
    now: u64,
    f: &mut dyn FnMut(&'static str, &Msg, u64),
) -> Result<usize> {
    sub.drain(|m| f(service, &m.into_msg(), now))
}

impl Ports for IpcPorts {
    fn wait_until(&mut self, deadline_ns: u64) {
        let deadline = match self.poll_ns {
            Some(p) => deadline_ns.min(crate::clock::now_ns() + p),
            None => deadline_ns,
        };
        let fd = if self.mode == WaitMode::Event { self.watched_fd } else { None };
        let readable = match self.listener.as_mut() {
            Some(l) => l.wait_until_or_readable(deadline, fd).1,
            None => {
                let now = crate::clock::now_ns();
                if deadline > now {
                    std::thread::sleep(Duration::from_nanos(deadline - now));
                }
                false
            }
        };
        self.readable |= readable;
    }

    fn receive(&mut self, now: u64, f: &mut dyn FnMut(&'static str, &Msg, u64)) -> Result<bool> {
        for input in &self.inputs {
            match input {
                InPort::Glove(s, sub) => drain(s, sub, now, f)?,
                InPort::Intent(s, sub) => drain(s, sub, now, f)?,
                InPort::Command(s, sub) => drain(s, sub, now, f)?,
                InPort::HandState(s, sub) => drain(s, sub, now, f)?,
                InPort::Feedback(s, sub) => drain(s, sub, now, f)?,
            };
        }
        Ok(std::mem::take(&mut self.readable))
    }

    fn send(&mut self, out: &mut Outbox) -> Result<()> {
        for (service, msg) in out.items() {
            let mut msg = *msg;
            if let (Some(r), Msg::HandState(s)) = (self.robot_inputs.as_mut(), &mut msg)
                && *service == services::HAND_STATE_TX
            {
                r.poll();
                r.apply(s);
            }
            for o in self.outputs.iter_mut().filter(|o| o.service == *service) {
                o.port.send(&msg)?;
                if let Some(w) = o.wakes {
                    let (_, waker, woken) = &mut self.wakers[w];
                    if !*woken {
                        waker.wake();
                        *woken = true;
                    }
                }
            }
        }
        out.clear();
        self.wakers.iter_mut().for_each(|w| w.2 = false);
        Ok(())
    }

    fn send_vitals(&mut self, heartbeat: Heartbeat, stats: StageStats) -> Result<()> {
        if let Some((h, s)) = &self.vitals {
            h.send(heartbeat)?;
            s.send(stats)?;
        }
        Ok(())
    }
}
