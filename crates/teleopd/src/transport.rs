//! iceoryx2 wiring: the shipped configuration, one node per stage process,
//! per-stream buffer sizes, and the explicit start-up handshake.
//!
//! iceoryx2's defaults are lossy (subscriber buffer 2, safe overflow), and a
//! publisher connects to subscribers lazily, so samples sent before a
//! subscriber is known are lost. Every stage therefore creates its
//! subscribers first, then its publishers, then waits until each publisher
//! sees the subscribers the configuration says it has, and only then calls
//! `update_connections()` and starts its loop.

use std::fmt::Debug;
use std::os::fd::RawFd;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::PortFactory as _;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;

use telehand_msgs::services;

/// The shipped iceoryx2 configuration (config/iceoryx2.toml).
pub const ICEORYX2_CONFIG: &str = include_str!("../../../config/iceoryx2.toml");

/// Buffering of one stream.
#[derive(Clone, Copy, Debug)]
pub struct StreamSpec {
    /// Samples a subscriber can queue.
    pub buffer: usize,
    /// Whether a full queue overwrites its oldest sample (true) or the
    /// publisher's send fails for that subscriber (false).
    pub safe_overflow: bool,
    /// Publishers allowed on the service.
    pub max_publishers: usize,
    /// Subscribers allowed on the service.
    pub max_subscribers: usize,
}

/// The buffering of every telehand service, in one place. Control streams
/// (intent, hand state) keep 64 samples, far more than the slowest consumer
/// can fall behind between two of its 1 kHz polls; the recorder reads the
/// same buffers.
pub fn spec_of(service: &str) -> StreamSpec {
    let control = StreamSpec { buffer: 64, safe_overflow: true, max_publishers: 2, max_subscribers: 4 };
    match service {
        services::HEARTBEAT | services::STAGE_STATS => {
            StreamSpec { buffer: 256, safe_overflow: true, max_publishers: 8, max_subscribers: 4 }
        }
        services::HAND_COMMAND => StreamSpec { buffer: 128, ..control },
        _ => control,
    }
}

/// Writes the shipped configuration where iceoryx2 can read it and makes
/// it the process's global configuration; `namespace` (run.ipc_namespace)
/// extends the resource prefix so concurrent daemons do not meet.
pub fn setup_iceoryx2(namespace: &str) -> Result<PathBuf> {
    let dir = std::env::temp_dir().join("telehand");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    // One file per call: threads of one process (a test binary's tests)
    // set up at once, and one thread's write or removal under another's
    // first read tore it (CI: "UnableToDeserializeContents" in
    // tests/wake.rs on a loaded machine). Only a process's first setup
    // reads the file, so no test here can provoke the race.
    static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path = dir.join(format!("iceoryx2-{}-{call}.toml", std::process::id()));
    let text = ICEORYX2_CONFIG.replace("prefix = \"telehand_\"", &format!("prefix = \"telehand_{namespace}\""));
    std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
    let file = iceoryx2::prelude::FilePath::new(path.to_string_lossy().as_bytes())
        .map_err(|e| anyhow::anyhow!("iceoryx2 config path {}: {e:?}", path.display()))?;
    iceoryx2::config::Config::setup_global_config_from_file(&file)
        .map_err(|e| anyhow::anyhow!("iceoryx2 config {}: {e:?}", path.display()))?;
    let _ = std::fs::remove_file(&path);
    Ok(path)
}

/// One stage's iceoryx2 node.
pub struct Transport {
    node: Node<ipc::Service>,
}

/// A publisher with its service, for the handshake.
pub struct Pub<T: Debug + ZeroCopySend + Copy + 'static> {
    service: PortFactory<ipc::Service, T, ()>,
    publisher: Publisher<ipc::Service, T, ()>,
    name: &'static str,
}

/// A subscriber.
pub struct Sub<T: Debug + ZeroCopySend + Copy + 'static> {
    subscriber: Subscriber<ipc::Service, T, ()>,
    _service: PortFactory<ipc::Service, T, ()>,
}

impl Transport {
    /// A node named after the stage; removes what dead nodes of a crashed
    /// earlier run left behind.
    pub fn new(stage: &str, namespace: &str) -> Result<Self> {
        setup_iceoryx2(namespace)?;
        let name = NodeName::new(&format!("telehand-{stage}")).map_err(|e| anyhow::anyhow!("node name: {e:?}"))?;
        let node = NodeBuilder::new()
            .name(&name)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<ipc::Service>()
            .map_err(|e| anyhow::anyhow!("creating iceoryx2 node for {stage}: {e:?}"))?;
        let _ = Node::<ipc::Service>::list(node.config(), |state| {
            if let NodeState::Dead(dead) = state {
                let _ = dead.try_remove_stale_resources();
            }
            CallbackProgression::Continue
        });
        Ok(Self { node })
    }

    fn service<T: Debug + ZeroCopySend + Copy + 'static>(
        &self,
        name: &str,
    ) -> Result<PortFactory<ipc::Service, T, ()>> {
        let spec = spec_of(name);
        let service_name: ServiceName = name.try_into().map_err(|e| anyhow::anyhow!("service name {name}: {e:?}"))?;
        self.node
            .service_builder(&service_name)
            .publish_subscribe::<T>()
            .subscriber_max_buffer_size(spec.buffer)
            .enable_safe_overflow(spec.safe_overflow)
            .max_publishers(spec.max_publishers)
            .max_subscribers(spec.max_subscribers)
            .history_size(0)
            .open_or_create()
            .map_err(|e| anyhow::anyhow!("opening service {name}: {e:?}"))
    }

    /// A publisher on `name`.
    pub fn publisher<T: Debug + ZeroCopySend + Copy + 'static>(&self, name: &'static str) -> Result<Pub<T>> {
        let service = self.service::<T>(name)?;
        let publisher = service
            .publisher_builder()
            .max_loaned_samples(4)
            .create()
            .map_err(|e| anyhow::anyhow!("publisher on {name}: {e:?}"))?;
        Ok(Pub { service, publisher, name })
    }

    /// A subscriber on `name`, with the stream's buffer.
    pub fn subscriber<T: Debug + ZeroCopySend + Copy + 'static>(&self, name: &'static str) -> Result<Sub<T>> {
        let service = self.service::<T>(name)?;
        let subscriber = service
            .subscriber_builder()
            .buffer_size(spec_of(name).buffer)
            .create()
            .map_err(|e| anyhow::anyhow!("subscriber on {name}: {e:?}"))?;
        Ok(Sub { subscriber, _service: service })
    }
}

impl<T: Debug + ZeroCopySend + Copy + 'static> Pub<T> {
    /// Waits until at least `n` subscribers are on the service (or `timeout`
    /// passes: an error naming the stream), then connects to them.
    pub fn handshake(&self, n: usize, timeout: Duration, stop: &AtomicBool) -> Result<()> {
        let start = Instant::now();
        loop {
            let have = self.service.dynamic_config().number_of_subscribers();
            if have >= n {
                break;
            }
            if stop.load(Ordering::Relaxed) {
                bail!("stopped while waiting for subscribers on {}", self.name);
            }
            if start.elapsed() > timeout {
                bail!("{}: {have} of {n} subscribers after {:?}", self.name, timeout);
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        self.publisher.update_connections().map_err(|e| anyhow::anyhow!("{}: connecting: {e:?}", self.name))?;
        Ok(())
    }

    /// Subscribers on the service now.
    pub fn subscribers(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }

    /// Sends a copy of `value`.
    pub fn send(&self, value: T) -> Result<()> {
        self.publisher.send_copy(value).map_err(|e| anyhow::anyhow!("{}: send: {e:?}", self.name))?;
        Ok(())
    }
}

impl<T: Debug + ZeroCopySend + Copy + 'static> Sub<T> {
    /// Calls `f` on every queued sample, oldest first.
    pub fn drain(&self, mut f: impl FnMut(T)) -> Result<usize> {
        let mut n = 0;
        while let Some(sample) = self.subscriber.receive().map_err(|e| anyhow::anyhow!("receive: {e:?}"))? {
            f(*sample);
            n += 1;
        }
        Ok(n)
    }
}

/// The event service that wakes `stage`'s loop.
fn wake_service(stage: &str) -> String {
    format!("telehand/wake/{stage}")
}

fn open_wake_service(
    node: &Node<ipc::Service>,
    stage: &str,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<ipc::Service>> {
    let name = wake_service(stage);
    let service_name: ServiceName =
        name.as_str().try_into().map_err(|e| anyhow::anyhow!("service name {name}: {e:?}"))?;
    node.service_builder(&service_name)
        .event()
        .max_notifiers(8)
        .max_listeners(2)
        .open_or_create()
        .map_err(|e| anyhow::anyhow!("opening event service {name}: {e:?}"))
}

/// Wakes another stage's loop (blocked in its [`WakeListener`]) as soon as
/// a sample for it is out, instead of leaving it to find the sample at its
/// next poll. Best effort: a lost wake-up costs at most one loop period,
/// the poll still runs.
pub struct Waker {
    notifier: iceoryx2::port::notifier::Notifier<ipc::Service>,
    _service: iceoryx2::service::port_factory::event::PortFactory<ipc::Service>,
}

impl Transport {
    /// A [`Waker`] of `stage` (its loop waits in a [`WakeListener`]).
    pub fn waker(&self, stage: &str) -> Result<Waker> {
        let service = open_wake_service(&self.node, stage)?;
        let notifier =
            service.notifier_builder().create().map_err(|e| anyhow::anyhow!("notifier for {stage}: {e:?}"))?;
        Ok(Waker { notifier, _service: service })
    }
}

impl Waker {
    /// Wakes the stage (ignoring a failure: the stage's poll is the fallback).
    pub fn wake(&self) {
        let _ = self.notifier.notify();
    }
}

/// How a stage loop waits in [`WakeListener::wait_until`] (`run.wait`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum WaitMode {
    /// Blocked in the kernel until a wake-up or the deadline: no CPU while
    /// idle, but every sample pays for waking an idle CPU.
    #[default]
    Event,
    /// Polls the listener, yielding the CPU between polls (so stages that
    /// share cores still run): the CPU never idles, for about a third of
    /// the event mode's latency, and a whole core per stage.
    Spin,
}

/// A stage loop's own wake-up listener: [`wait_until`](Self::wait_until)
/// blocks the loop thread itself on the stage's event service until a
/// [`Waker`] fires or a deadline passes: one kernel wake-up per sample.
/// (A listener thread that unparked the loop, as the stages had before,
/// took two wake-ups and doubled the hop: `benches/ipc_hop`.)
pub struct WakeListener {
    listener: iceoryx2::port::listener::Listener<ipc::Service>,
    _service: iceoryx2::service::port_factory::event::PortFactory<ipc::Service>,
    stage: String,
    failed: bool,
    mode: WaitMode,
}

impl Transport {
    /// The [`WakeListener`] of `stage`, on this node (use it on the thread
    /// that made the transport), waiting the `mode` way.
    pub fn wake_listener(&self, stage: &str, mode: WaitMode) -> Result<WakeListener> {
        let service = open_wake_service(&self.node, stage)?;
        let listener =
            service.listener_builder().create().map_err(|e| anyhow::anyhow!("wake listener of {stage}: {e:?}"))?;
        Ok(WakeListener { listener, _service: service, stage: stage.to_string(), failed: false, mode })
    }
}

impl WakeListener {
    /// Waits until a wake-up (returns true) or `deadline_ns` on the
    /// monotonic clock (false); every wake-up already pending is consumed.
    /// A signal ends the wait early (false). Should the listener fail, it
    /// says so once and sleeps to the deadline from then on: the loop
    /// falls back to polling at its rate.
    pub fn wait_until(&mut self, deadline_ns: u64) -> bool {
        self.wait_until_or_readable(deadline_ns, None).0
    }

    /// As [`wait_until`](Self::wait_until), and also ends when `extra` (a
    /// descriptor of the stage's own, e.g. a UDP glove's socket) becomes
    /// readable: returns (woken, `extra` readable). The descriptor is only
    /// polled, never read. Event mode only: in spin mode `extra` is not
    /// watched.
    pub fn wait_until_or_readable(&mut self, deadline_ns: u64, extra: Option<RawFd>) -> (bool, bool) {
        let now = crate::clock::now_ns();
        if now >= deadline_ns {
            return (false, false);
        }
        let timeout = deadline_ns - now;
        if self.failed {
            std::thread::sleep(Duration::from_nanos(timeout));
            return (false, false);
        }
        if self.mode == WaitMode::Spin {
            return (self.spin_until(deadline_ns), false);
        }
        // The listener's own `timed_wait` is a socket receive timeout, which
        // the kernel rounds up to whole scheduler ticks (4 ms at 250 Hz);
        // `ppoll` on its descriptor ends on the deadline (an hrtimer), and
        // `try_wait` then consumes what arrived.
        // SAFETY: the descriptor is only polled, never closed; the listener
        // that owns it outlives this call.
        let raw = unsafe { self.listener.file_descriptor().native_handle() };
        let mut fds = [
            libc::pollfd { fd: raw, events: libc::POLLIN, revents: 0 },
            libc::pollfd { fd: extra.unwrap_or(-1), events: libc::POLLIN, revents: 0 },
        ];
        let ts = libc::timespec {
            tv_sec: (timeout / 1_000_000_000) as libc::time_t,
            tv_nsec: (timeout % 1_000_000_000) as libc::c_long,
        };
        let n: libc::nfds_t = if extra.is_some() { 2 } else { 1 };
        // SAFETY: `n` valid pollfds and a timespec, all ours; no signal mask.
        // (A negative fd is ignored by poll.)
        let ready = unsafe { libc::ppoll(fds.as_mut_ptr(), n, &ts, std::ptr::null()) };
        if ready < 0 {
            let e = std::io::Error::last_os_error();
            if e.kind() == std::io::ErrorKind::Interrupted {
                return (false, false); // a signal (a stop): the loop looks at its flag
            }
            return (self.fail(&e), false);
        }
        if ready == 0 {
            return (false, false);
        }
        let readable = extra.is_some() && fds[1].revents & libc::POLLIN != 0;
        if fds[0].revents == 0 {
            return (false, readable);
        }
        match self.listener.try_wait(|_| {}) {
            Ok(n) => (n > 0, readable),
            Err(e) => (self.fail(&e), readable),
        }
    }

    fn spin_until(&mut self, deadline_ns: u64) -> bool {
        loop {
            match self.listener.try_wait(|_| {}) {
                Ok(0) => {}
                Ok(_) => return true,
                Err(e) => return self.fail(&e),
            }
            if crate::clock::now_ns() >= deadline_ns {
                return false;
            }
            std::thread::yield_now();
        }
    }

    fn fail(&mut self, e: &dyn Debug) -> bool {
        tracing::warn!("wake listener of {} failed ({e:?}); the stage falls back to polling", self.stage);
        self.failed = true;
        false
    }
}
