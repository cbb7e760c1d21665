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
    /// Sequence number not above the last accepted one (duplicate or
    /// reordered).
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
            + self.stale
    }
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
        Ok(Self { socket, buf: [0; 2048], counters: UdpCounters::default(), last_seq: None, last_error: None })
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

    /// Forgets the last sequence number (the sender restarted).
    pub fn reset_sequence(&mut self) {
        self.last_seq = None;
    }

    /// The next valid sample queued on the socket, or `None` if none is.
    pub fn try_recv(&mut self) -> Result<Option<GloveSample>> {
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
                Ok(s) => {
                    if self.last_seq.is_some_and(|l| s.header.seq <= l) {
                        self.counters.stale += 1;
                        continue;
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

impl GloveSource for UdpGloveBridge {
    fn next_sample(&mut self) -> Result<Option<GloveSample>> {
        self.try_recv()
    }
}
