//! The UDP bridge from a glove vendor SDK running in another process or
//! on another machine.

use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};

use telehand_msgs::GloveSample;

use crate::datagram::{DatagramError, decode_datagram};
use crate::{GloveError, GloveSource, Result};

/// Counts of datagrams received, accepted and dropped (by reason).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UdpCounters {
    /// Datagrams received (valid or not).
    pub received: u64,
    /// Datagrams turned into samples.
    pub accepted: u64,
    /// Wrong length.
    pub bad_length: u64,
    /// Wrong magic.
    pub bad_magic: u64,
    /// Unknown version.
    pub bad_version: u64,
    /// Checksum mismatch.
    pub bad_checksum: u64,
    /// Wrong encoder count.
    pub bad_count: u64,
    /// NaN or infinite encoder.
    pub non_finite: u64,
    /// Sequence number or sample time not above the last accepted one's
    /// (duplicated, replayed or reordered).
    pub out_of_order: u64,
    /// Older than the maximum age on arrival ([`UdpGloveBridge::with_max_age`],
    /// [`UdpGloveBridge::try_recv_at`]).
    pub stale: u64,
}

impl UdpCounters {
    /// All dropped datagrams.
    pub fn dropped(&self) -> u64 {
        self.bad_length
            + self.bad_magic
            + self.bad_version
            + self.bad_checksum
            + self.bad_count
            + self.non_finite
            + self.out_of_order
            + self.stale
    }

    /// Dropped datagrams that could not be read at all.
    pub fn malformed(&self) -> u64 {
        self.bad_length + self.bad_magic + self.bad_version + self.bad_checksum + self.bad_count + self.non_finite
    }
}

/// Within this long of the last accepted datagram a lower sequence number
/// is a replay or a reordering; after it, a sender that restarted (and
/// numbers from 0 again) is followed ([`UdpGloveBridge::try_recv_at`]).
pub const SENDER_RESTART_SILENCE_NS: u64 = 1_000_000_000;

/// How long the receiver-side offset of the sender's clock is the minimum
/// of (arrival − stamp) over, before it may rise again (clock drift).
const OFFSET_WINDOW_NS: u64 = 2_000_000_000;

/// The sender's clock seen from the receiver: `offset` = the smallest
/// (arrival − stamp) seen, a datagram's stamp + `offset` its time on the
/// receiver's clock (its transit time above the fastest one seen is its
/// age).
#[derive(Clone, Copy, Debug)]
struct SenderClock {
    offset: i128,
    window_min: i128,
    window_end: u64,
}

/// Receives version-1 glove datagrams (`docs/glove-udp.md`) on a
/// non-blocking UDP socket. [`UdpGloveBridge::try_recv`] drains the
/// socket's queue until it finds a valid datagram or the queue is empty;
/// malformed, stale or duplicate datagrams are counted and dropped. No
/// thread, no clock: the daemon polls it.
#[derive(Debug)]
pub struct UdpGloveBridge {
    socket: UdpSocket,
    buf: [u8; 2048],
    counters: UdpCounters,
    last_seq: Option<u64>,
    last_stamp: u64,
    last_accepted_ns: Option<u64>,
    clock: Option<SenderClock>,
    max_age_ns: Option<u64>,
    last_error: Option<DatagramError>,
}

impl UdpGloveBridge {
    /// Binds a socket (e.g. `"0.0.0.0:27015"`, or port 0 for any).
    pub fn bind(addr: impl ToSocketAddrs) -> Result<Self> {
        Self::from_socket(UdpSocket::bind(addr).map_err(GloveError::Socket)?)
    }

    /// Uses a socket it is handed (set to non-blocking).
    pub fn from_socket(socket: UdpSocket) -> Result<Self> {
        socket.set_nonblocking(true).map_err(GloveError::Socket)?;
        Ok(Self {
            socket,
            buf: [0; 2048],
            counters: UdpCounters::default(),
            last_seq: None,
            last_stamp: 0,
            last_accepted_ns: None,
            clock: None,
            max_age_ns: None,
            last_error: None,
        })
    }

    /// With [`UdpGloveBridge::try_recv_at`], a datagram whose transit took
    /// longer than the fastest one seen by more than `max_age_ns` is stale:
    /// counted and dropped.
    pub fn with_max_age(mut self, max_age_ns: u64) -> Self {
        self.max_age_ns = Some(max_age_ns);
        self
    }

    /// The bound address.
    pub fn local_addr(&self) -> Result<SocketAddr> {
        self.socket.local_addr().map_err(GloveError::Socket)
    }

    /// The counters.
    pub fn counters(&self) -> UdpCounters {
        self.counters
    }

    /// Why the last dropped datagram was dropped.
    pub fn last_error(&self) -> Option<DatagramError> {
        self.last_error
    }

    /// Forgets the last sequence number and the sender's clock (the sender
    /// restarted).
    pub fn reset_sequence(&mut self) {
        self.last_seq = None;
        self.last_stamp = 0;
        self.clock = None;
    }

    /// The next valid sample queued on the socket, or `None` if none is,
    /// stamped as the sender stamped it. Without a time there is no age and
    /// no restart detection: see [`UdpGloveBridge::try_recv_at`].
    pub fn try_recv(&mut self) -> Result<Option<GloveSample>> {
        self.receive(None)
    }

    /// The next valid sample queued on the socket at `now_ns` (the
    /// receiver's monotonic clock), restamped onto that clock: the sender's
    /// stamp plus the smallest (arrival − stamp) seen, so the samples keep
    /// the sender's spacing without the network's jitter and their order.
    /// A datagram older than the maximum age on arrival is `stale`; one
    /// numbered or stamped not above the last accepted is `out_of_order`,
    /// unless nothing was accepted for [`SENDER_RESTART_SILENCE_NS`] (a
    /// restarted sender, followed from its first datagram).
    pub fn try_recv_at(&mut self, now_ns: u64) -> Result<Option<GloveSample>> {
        self.receive(Some(now_ns))
    }

    fn receive(&mut self, now: Option<u64>) -> Result<Option<GloveSample>> {
        loop {
            let n = match self.socket.recv(&mut self.buf) {
                Ok(n) => n,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => return Ok(None),
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                // ICMP "port unreachable" from an earlier send shows up here
                // on some platforms: not a glove problem.
                Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => continue,
                Err(e) => return Err(GloveError::Socket(e)),
            };
            self.counters.received += 1;
            match decode_datagram(&self.buf[..n]) {
                Ok(mut s) => {
                    let older =
                        self.last_seq.is_some_and(|l| s.header.seq <= l || s.header.stamp_ns <= self.last_stamp);
                    if older {
                        let restarted = now
                            .zip(self.last_accepted_ns)
                            .is_some_and(|(now, last)| now.saturating_sub(last) >= SENDER_RESTART_SILENCE_NS);
                        if !restarted {
                            self.counters.out_of_order += 1;
                            continue;
                        }
                        self.reset_sequence();
                    }
                    if let Some(now) = now {
                        let mapped = self.map_stamp(s.header.stamp_ns, now);
                        if self.max_age_ns.is_some_and(|max| now.saturating_sub(mapped) > max) {
                            self.counters.stale += 1;
                            continue;
                        }
                        self.last_accepted_ns = Some(now);
                        self.last_stamp = s.header.stamp_ns;
                        s.header.stamp_ns = mapped;
                    } else {
                        self.last_stamp = s.header.stamp_ns;
                    }
                    self.last_seq = Some(s.header.seq);
                    self.counters.accepted += 1;
                    return Ok(Some(s));
                }
                Err(e) => {
                    let c = &mut self.counters;
                    match e {
                        DatagramError::Length(_) => c.bad_length += 1,
                        DatagramError::Magic => c.bad_magic += 1,
                        DatagramError::Version(_) => c.bad_version += 1,
                        DatagramError::Checksum => c.bad_checksum += 1,
                        DatagramError::EncoderCount(_) => c.bad_count += 1,
                        DatagramError::NonFinite(_) => c.non_finite += 1,
                    }
                    self.last_error = Some(e);
                }
            }
        }
    }
}

impl UdpGloveBridge {
    /// `stamp` (sender's clock) on the receiver's clock at arrival `now`;
    /// never later than `now`, and increasing with `stamp`.
    fn map_stamp(&mut self, stamp: u64, now: u64) -> u64 {
        let transit = now as i128 - stamp as i128;
        let c = self.clock.get_or_insert(SenderClock {
            offset: transit,
            window_min: transit,
            window_end: now + OFFSET_WINDOW_NS,
        });
        // Faster than any before: the offset falls at once (never a stamp
        // in the future). Each window's minimum then becomes the offset, so
        // it may also rise as the two clocks drift apart.
        c.offset = c.offset.min(transit);
        c.window_min = c.window_min.min(transit);
        if now >= c.window_end {
            c.offset = c.window_min;
            c.window_min = transit;
            c.window_end = now + OFFSET_WINDOW_NS;
        }
        (stamp as i128 + c.offset).clamp(0, now as i128) as u64
    }
}

impl GloveSource for UdpGloveBridge {
    fn next_sample(&mut self) -> Result<Option<GloveSample>> {
        self.try_recv()
    }

    fn next_sample_at(&mut self, now_ns: u64) -> Result<Option<GloveSample>> {
        self.try_recv_at(now_ns)
    }

    fn readable_fd(&self) -> Option<std::os::fd::RawFd> {
        use std::os::fd::AsRawFd as _;
        Some(self.socket.as_raw_fd())
    }

    fn drops(&self) -> crate::SourceDrops {
        let c = &self.counters;
        crate::SourceDrops { malformed: c.malformed(), stale: c.stale, out_of_order: c.out_of_order }
    }
}
