//! Deterministic network channel model for telehand (issue 6): what
//! Linux `tc netem` offers, driven by an injected clock and a seed, with
//! netem's known faults fixed.
//!
//! ```
//! use telehand_link_emulator::{Channel, Nanos, Profile, PushOutcome};
//!
//! // The paper's 5G link: 20 ms one-way, std 3.54 ms, 0.1 % loss, in order.
//! let profile = Profile::builtin("5g")?;
//! let mut ch: Channel<Vec<u8>> = Channel::new(&profile, 42)?;
//!
//! // The daemon's link process: push what was sent, pop what is due.
//! for i in 0..100u64 {
//!     let now = Nanos::from_millis(10 * i);
//!     let _fate: PushOutcome = ch.push(vec![i as u8; 32], now);
//!     ch.pop_ready(now, |d| assert!(d.delivery_time <= now));
//! }
//! ch.pop_ready(Nanos::MAX, |_| {});
//! let s = ch.stats();
//! assert_eq!(s.sent, 100);
//! assert_eq!(s.delivered + s.lost(), 100);
//! assert_eq!(s.reordered, 0); // FIFO
//! assert!((s.delay.mean_ms() - 20.0).abs() < 2.0);
//! # Ok::<(), telehand_link_emulator::Error>(())
//! ```
//!
//! # Model
//!
//! A [`Profile`] (TOML, see `profiles/*.toml`) configures one direction:
//! delay ([`DelayConfig`]: uniform, normal, pareto, paretonormal, empirical
//! or trace; jitter; correlation; floor; FIFO), loss ([`LossConfig`]:
//! random with correlation, or Gilbert-Elliott), duplication and corruption
//! ([`EventConfig`]), reordering ([`ReorderConfig`]), a rate limit with
//! per-packet overhead ([`RateConfig`]) and a queue limit. A [`Channel`]
//! runs one direction; a [`Link`] holds both with independent RNG streams.
//! Built-in profiles: `ideal`, `lan`, `5g`, `wan-lossy`, `satellite`
//! ([`Profile::builtin`]); users load their own with
//! [`Profile::from_file`]. Corruption flips one bit of a [`Corruptible`]
//! payload; a receiver detects it with [`Crc32`].
//!
//! Delays are never negative: a sampled delay below `delay.min_ms`
//! (default 0) is raised to it and counted in
//! [`ChannelStats::delay_truncated`].
//!
//! # netem's faults, and what is done instead
//!
//! 1. **Correlation distorts the distribution.** netem correlates a random
//!    value with the previous one by a weighted blend of uniforms,
//!    `next = (1−ρ)·U + ρ·last`. The blend is not uniform any more: its
//!    standard deviation shrinks by √((1−ρ)/(1+ρ)) (to 58 % at ρ = 0.5),
//!    so the configured jitter is not what one gets, the tails vanish, and
//!    a correlated loss of p is much rarer than p. Here a delay is driven
//!    by a Gaussian AR(1) process mapped through the target quantile
//!    function (a Gaussian copula), whose coefficient is calibrated so the
//!    delays' lag-1 correlation is the one asked for; the marginal is
//!    exactly the configured distribution. A correlated loss (duplication,
//!    corruption, reordering) is a two-state Markov chain with the exact
//!    rate and lag-1 correlation. Tests: `tests/netem_faults.rs`
//!    (`correlated_delay_keeps_its_distribution`,
//!    `correlated_loss_keeps_its_rate`, and the same on netem's blend, to
//!    show the fault).
//! 2. **Jitter reorders.** netem delivers in delay order, so jitter larger
//!    than the send interval reorders packets unless a `rate` happens to
//!    be set. Here that is a choice: `delay.fifo = true` delivers no
//!    packet before one sent earlier (delivery = max(sampled, previous
//!    delivery)); `fifo = false` is netem's behaviour. Test:
//!    `fifo_never_reorders` (and `jitter_reorders_without_fifo`).
//! 3. **Gilbert-Elliott's parameters are confusing.** netem's `gemodel p
//!    r 1-h 1-k` takes h and k as *delivery* probabilities while other
//!    texts use them as loss probabilities. Here the fields are named for
//!    what they are: `p` = P(good→bad), `r` = P(bad→good), `one_minus_h` =
//!    P(loss | bad), `one_minus_k` = P(loss | good); the stationary loss
//!    rate is (p·(1−h) + r·(1−k))/(p+r) and the mean bad sojourn 1/r
//!    ([`LossConfig::GilbertElliott`]). Tests: `gilbert_elliott_loss_rate`,
//!    `gilbert_elliott_burst_lengths`.
//!
//! Two smaller departures, both documented where they apply: loss is
//! decided before duplication, so the loss rate is exactly the configured
//! one (netem lets a duplicate cancel a loss); and a rate limit only
//! serialises packets, it does not force FIFO delivery.
#![warn(missing_docs)]

mod bernoulli;
mod channel;
mod channel_stats;
mod corruptible;
mod crc32;
mod delay_config;
mod delay_sampler;
mod delivered;
mod direction;
mod distribution;
mod error;
mod event_config;
mod in_flight;
mod link;
mod loss_config;
mod loss_process;
mod math;
mod nanos;
mod order_tracker;
mod profile;
mod push_outcome;
mod rate_config;
mod reorder_config;
mod rng_util;
mod running_stats;

pub use channel::Channel;
pub use channel_stats::ChannelStats;
pub use corruptible::Corruptible;
pub use crc32::Crc32;
pub use delay_config::DelayConfig;
pub use delivered::Delivered;
pub use direction::Direction;
pub use distribution::Distribution;
pub use error::{Error, Result};
pub use event_config::EventConfig;
pub use link::Link;
pub use loss_config::LossConfig;
pub use nanos::Nanos;
pub use profile::Profile;
pub use push_outcome::PushOutcome;
pub use rate_config::RateConfig;
pub use reorder_config::ReorderConfig;
pub use running_stats::RunningStats;

/// The types most users need.
pub mod prelude {
    pub use crate::{Channel, Corruptible, Delivered, Direction, Link, Nanos, Profile, PushOutcome};
}
