//! Property tests over random profiles and send schedules.

use proptest::prelude::*;
use telehand_link_emulator::{
    Channel, DelayConfig, Delivered, Distribution, EventConfig, LossConfig, Nanos, Profile, RateConfig, ReorderConfig,
};

fn arb_profile(lossless: bool) -> impl Strategy<Value = Profile> {
    (
        prop_oneof![
            Just(Distribution::Uniform),
            Just(Distribution::Normal),
            Just(Distribution::Pareto),
            Just(Distribution::ParetoNormal),
            Just(Distribution::Empirical),
            Just(Distribution::Trace),
        ],
        0.0..100.0f64,
        0.0..50.0f64,
        0.0..0.95f64,
        0.0..20.0f64,
        any::<bool>(),
        (0.0..0.5f64, 0.0..0.3f64, 0.0..0.3f64, 0.0..0.3f64, 1u32..5),
        prop_oneof![Just(0u64), 100_000u64..100_000_000],
        prop::collection::vec(0.0..200.0f64, 1..20),
    )
        .prop_map(move |(dist, mean, jitter, corr, min, fifo, (loss, dup, reo, cor, gap), bps, samples)| {
            let uses = dist.uses_samples();
            Profile {
                name: "prop".into(),
                delay: DelayConfig {
                    distribution: dist,
                    mean_ms: if uses { 0.0 } else { mean },
                    jitter_ms: if uses { 0.0 } else { jitter },
                    correlation: if dist == Distribution::Trace { 0.0 } else { corr },
                    min_ms: min,
                    fifo,
                    samples_ms: if uses { samples } else { Vec::new() },
                    csv: None,
                },
                loss: if lossless {
                    LossConfig::None
                } else {
                    LossConfig::Random { probability: loss, correlation: corr }
                },
                duplicate: EventConfig { probability: dup, correlation: 0.0 },
                reorder: ReorderConfig { probability: if fifo { 0.0 } else { reo }, correlation: 0.0, gap },
                corrupt: EventConfig { probability: cor, correlation: 0.0 },
                rate: RateConfig { bits_per_second: bps, overhead_bytes: 20 },
                queue_limit: 1_000_000,
                ..Profile::default()
            }
        })
}

/// Send gaps in µs and pop times interleaved; returns deliveries and the channel.
/// (time popped at, delivery) pairs.
type Popped = Vec<(Nanos, Delivered<Vec<u8>>)>;

fn drive(p: &Profile, seed: u64, gaps: &[u64]) -> (Popped, Channel<Vec<u8>>) {
    let mut ch: Channel<Vec<u8>> = Channel::new(p, seed).unwrap();
    let mut t = Nanos::ZERO;
    let mut out = Vec::new();
    for (i, g) in gaps.iter().enumerate() {
        t = t + Nanos::from_micros(*g);
        ch.push(vec![i as u8; 16], t);
        ch.pop_ready(t, |d| out.push((t, d)));
    }
    ch.pop_ready(Nanos::MAX, |d| out.push((Nanos::MAX, d)));
    (out, ch)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Nothing arrives before its send time plus the minimum delay, nor
    /// before the time it is popped at; FIFO profiles never reorder.
    #[test]
    fn nothing_before_send_plus_min_delay(p in arb_profile(false), seed in any::<u64>(),
                                          gaps in prop::collection::vec(0u64..50_000, 1..300)) {
        let (out, ch) = drive(&p, seed, &gaps);
        let min = Nanos::from_millis_f64(p.delay.min_ms);
        for (popped_at, d) in &out {
            prop_assert!(d.delivery_time >= d.send_time + min);
            prop_assert!(d.delivery_time <= *popped_at);
        }
        if p.delay.fifo {
            prop_assert_eq!(ch.stats().reordered, 0);
            prop_assert!(out.windows(2).all(|w| w[0].1.id <= w[1].1.id));
        }
        let s = ch.stats();
        prop_assert_eq!(s.sent, gaps.len() as u64);
        prop_assert_eq!(s.delivered, out.len() as u64);
        prop_assert_eq!(s.sent + s.duplicated, s.delivered + s.lost());
    }

    /// With zero loss and room in the queue, every message arrives (a
    /// duplicate adds a copy, never replaces one).
    #[test]
    fn zero_loss_loses_nothing(p in arb_profile(true), seed in any::<u64>(),
                               gaps in prop::collection::vec(0u64..50_000, 1..300)) {
        let (out, ch) = drive(&p, seed, &gaps);
        let mut seen = vec![false; gaps.len()];
        for (_, d) in &out {
            seen[d.id as usize] = true;
        }
        prop_assert!(seen.iter().all(|&s| s));
        prop_assert_eq!(ch.stats().lost(), 0);
        prop_assert_eq!(ch.stats().delivered, gaps.len() as u64 + ch.stats().duplicated);
    }

    /// Same seed, same profile, same calls: the same fates, bit for bit.
    #[test]
    fn same_seed_same_outcome(p in arb_profile(false), seed in any::<u64>(),
                              gaps in prop::collection::vec(0u64..50_000, 1..300)) {
        let (a, ca) = drive(&p, seed, &gaps);
        let (b, cb) = drive(&p, seed, &gaps);
        prop_assert_eq!(&a, &b);
        prop_assert_eq!(ca.stats(), cb.stats());
        prop_assert_eq!(ca.stats().delay.mean_ms().to_bits(), cb.stats().delay.mean_ms().to_bits());
    }
}

/// Different seeds give different fates (the seed is used).
#[test]
fn different_seeds_differ() {
    let p = Profile::builtin("wan-lossy").unwrap();
    let gaps = vec![1000u64; 2000];
    let (a, _) = drive(&p, 1, &gaps);
    let (b, _) = drive(&p, 2, &gaps);
    assert_ne!(a, b);
}
