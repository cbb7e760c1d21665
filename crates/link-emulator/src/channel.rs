use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::bernoulli::CorrelatedBernoulli;
use crate::delay_sampler::DelaySampler;
use crate::in_flight::{Entry, InFlight};
use crate::loss_process::{LossKind, LossProcess};
use crate::order_tracker::OrderTracker;
use crate::{ChannelStats, Corruptible, Delivered, Nanos, Profile, PushOutcome, Result};

/// Most entries preallocated up front; a larger `queue_limit` grows the
/// queue during warm-up, never past the limit.
const PREALLOCATE: usize = 4096;

/// One direction of a link: messages go in with their send time and come
/// out when their delivery time has come.
///
/// Time is always an argument ([`Nanos`] on the caller's monotonic clock);
/// nothing here reads a clock, sleeps or spawns. Every random choice comes
/// from one ChaCha8 stream seeded by `(seed, stream)` and is drawn in a
/// fixed order per push, so the same seed, profile and sequence of calls
/// give the same fates bit for bit.
///
/// Per push, in order: loss (decided once per message), duplication, then
/// per copy: queue limit, corruption, rate (serialisation), reordering or
/// delay, FIFO.
pub struct Channel<T> {
    name: String,
    rng: ChaCha8Rng,
    delay: DelaySampler,
    loss: LossProcess,
    duplicate: CorrelatedBernoulli,
    corrupt: CorrelatedBernoulli,
    reorder: CorrelatedBernoulli,
    reorder_gap: u64,
    reorder_counter: u64,
    /// (bit/s, overhead bits), when rate limited.
    rate: Option<(u64, u64)>,
    tx_free_at: Nanos,
    fifo: bool,
    last_delivery: Nanos,
    queue: InFlight<T>,
    queue_limit: usize,
    next_id: u64,
    order: OrderTracker,
    stats: ChannelStats,
}

impl<T> std::fmt::Debug for Channel<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Channel")
            .field("profile", &self.name)
            .field("in_flight", &self.queue.len())
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

impl<T> Channel<T> {
    /// A channel following `profile`, with the RNG seeded by `seed` (stream 0).
    pub fn new(profile: &Profile, seed: u64) -> Result<Self> {
        Self::with_stream(profile, seed, 0)
    }

    /// As [`Channel::new`], on an independent RNG stream of the same seed
    /// (a [`Link`](crate::Link) uses streams 0 and 1 for its two directions).
    pub fn with_stream(profile: &Profile, seed: u64, stream: u64) -> Result<Self> {
        profile.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        let fifo = profile.delay.fifo;
        let cap = profile.queue_limit.min(PREALLOCATE);
        Ok(Channel {
            name: profile.name.clone(),
            rng,
            delay: DelaySampler::new(&profile.delay),
            loss: LossProcess::new(&profile.loss),
            duplicate: CorrelatedBernoulli::new(profile.duplicate.probability, profile.duplicate.correlation),
            corrupt: CorrelatedBernoulli::new(profile.corrupt.probability, profile.corrupt.correlation),
            reorder: CorrelatedBernoulli::new(profile.reorder.probability, profile.reorder.correlation),
            reorder_gap: u64::from(profile.reorder.gap.max(1)),
            reorder_counter: 0,
            rate: (profile.rate.bits_per_second > 0)
                .then_some((profile.rate.bits_per_second, profile.rate.overhead_bytes.saturating_mul(8))),
            tx_free_at: Nanos::ZERO,
            fifo,
            last_delivery: Nanos::ZERO,
            queue: InFlight::new(fifo, cap),
            queue_limit: profile.queue_limit,
            next_id: 0,
            order: OrderTracker::with_capacity(cap),
            stats: ChannelStats::default(),
        })
    }

    /// The profile's name.
    pub fn profile_name(&self) -> &str {
        &self.name
    }

    /// What the channel has done so far.
    pub fn stats(&self) -> &ChannelStats {
        &self.stats
    }

    /// Copies in flight.
    pub fn in_flight(&self) -> usize {
        self.queue.len()
    }

    /// When the next copy becomes ready, if any is in flight (to sleep until).
    pub fn next_delivery_time(&self) -> Option<Nanos> {
        self.queue.peek_time()
    }

    /// Hands every copy whose delivery time is at or before `now` to `out`,
    /// earliest first (ties in push order). Returns how many.
    pub fn pop_ready(&mut self, now: Nanos, mut out: impl FnMut(Delivered<T>)) -> usize {
        let mut n = 0;
        while let Some(t) = self.queue.peek_time() {
            if t > now {
                break;
            }
            let Some(e) = self.queue.pop() else { break };
            out(self.deliver(e));
            n += 1;
        }
        n
    }

    /// The earliest copy whose delivery time is at or before `now`, if any.
    pub fn pop_one(&mut self, now: Nanos) -> Option<Delivered<T>> {
        if self.queue.peek_time()? > now {
            return None;
        }
        let e = self.queue.pop()?;
        Some(self.deliver(e))
    }

    #[inline]
    fn deliver(&mut self, e: Entry<T>) -> Delivered<T> {
        if self.order.deliver(e.seq) {
            self.stats.reordered += 1;
        }
        self.stats.delivered += 1;
        self.stats.delay.push(e.time.as_nanos().saturating_sub(e.send_time.as_nanos()));
        Delivered {
            payload: e.payload,
            id: e.id,
            send_time: e.send_time,
            delivery_time: e.time,
            duplicate: e.duplicate,
            corrupted: e.corrupted,
        }
    }
}

impl<T: Clone + Corruptible> Channel<T> {
    /// Sends `msg` at `send_time` and decides its fate.
    ///
    /// Send times should not go backwards (the daemon's clock is
    /// monotonic); if they do, the message is still handled, but a rate
    /// limit serialises it after the previous one.
    pub fn push(&mut self, msg: T, send_time: Nanos) -> PushOutcome {
        let id = self.next_id;
        self.next_id += 1;
        self.stats.sent += 1;
        match self.loss.sample(&mut self.rng) {
            Some(LossKind::Random) => {
                self.stats.lost_random += 1;
                return PushOutcome::Lost { burst: false };
            }
            Some(LossKind::Burst) => {
                self.stats.lost_burst += 1;
                return PushOutcome::Lost { burst: true };
            }
            None => {}
        }
        let dup = self.duplicate.sample(&mut self.rng);
        if dup {
            self.stats.duplicated += 1;
            let copy = msg.clone();
            let first = self.enqueue(msg, id, send_time, false);
            let second = self.enqueue(copy, id, send_time, true);
            match (first, second) {
                (Some(t), d) => PushOutcome::Queued { delivery_time: t, duplicate_delivery_time: d },
                (None, Some(t)) => PushOutcome::Queued { delivery_time: t, duplicate_delivery_time: None },
                (None, None) => PushOutcome::QueueFull,
            }
        } else {
            match self.enqueue(msg, id, send_time, false) {
                Some(t) => PushOutcome::Queued { delivery_time: t, duplicate_delivery_time: None },
                None => PushOutcome::QueueFull,
            }
        }
    }

    #[inline]
    fn enqueue(&mut self, mut payload: T, id: u64, send_time: Nanos, duplicate: bool) -> Option<Nanos> {
        if self.queue.len() >= self.queue_limit {
            self.stats.dropped_queue_full += 1;
            return None;
        }
        let bits = payload.bit_len();
        let corrupted = !self.corrupt.is_never() && self.corrupt.sample(&mut self.rng) && bits > 0;
        if corrupted {
            let bit = (self.rng.next_u64() % bits as u64) as usize;
            payload.flip_bit(bit);
            self.stats.corrupted += 1;
        }
        let mut t = send_time;
        if let Some((bps, overhead)) = self.rate {
            let start = t.max(self.tx_free_at);
            let wire = bits as u128 + overhead as u128;
            let tx = (wire * 1_000_000_000).div_ceil(bps as u128);
            let end = start + Nanos(u64::try_from(tx).unwrap_or(u64::MAX));
            self.tx_free_at = end;
            t = end;
        }
        let immediate = if self.reorder.is_never() {
            false
        } else if self.reorder_counter + 1 >= self.reorder_gap && self.reorder.sample(&mut self.rng) {
            self.reorder_counter = 0;
            true
        } else {
            self.reorder_counter += 1;
            false
        };
        let d = if immediate {
            self.delay.min()
        } else {
            let (d, truncated) = self.delay.sample(&mut self.rng);
            if truncated {
                self.stats.delay_truncated += 1;
            }
            d
        };
        let mut time = t + d;
        if self.fifo {
            time = time.max(self.last_delivery);
            self.last_delivery = time;
        }
        let seq = self.order.enqueue();
        self.queue.push(Entry { time, seq, id, send_time, duplicate, corrupted, payload });
        Some(time)
    }
}
