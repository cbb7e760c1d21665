use serde::{Deserialize, Serialize};

/// Rate limit, netem's `rate RATE [PACKETOVERHEAD]`.
///
/// A packet of b bits (its [`Corruptible::bit_len`](crate::Corruptible::bit_len)
/// plus `overhead_bytes`·8) takes ⌈b·10⁹ / `bits_per_second`⌉ ns to
/// serialise, and cannot start before the previous packet has finished;
/// its propagation delay is then added. Unlike netem, the rate does not
/// force first-in-first-out delivery: that is [`DelayConfig::fifo`](crate::DelayConfig::fifo).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RateConfig {
    /// Link rate in bit/s; 0 means unlimited.
    pub bits_per_second: u64,
    /// Bytes added to each packet on the wire (headers, framing).
    pub overhead_bytes: u64,
}
