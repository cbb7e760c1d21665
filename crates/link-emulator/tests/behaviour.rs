//! Duplication, reordering, corruption, rate, queue limit, truncation.
//! Rates are checked within 5 binomial standard errors at the stated N.

mod common;

use common::*;
use telehand_link_emulator::{Channel, Crc32, Nanos, Profile, PushOutcome};

fn rate_ok(count: u64, n: u64, p: f64, what: &str) {
    let f = count as f64 / n as f64;
    let se = (p * (1.0 - p) / n as f64).sqrt();
    assert!((f - p).abs() < 5.0 * se, "{what}: {f} vs {p}");
}

#[test]
fn duplication_rate_matches() {
    let n = 100_000;
    let prof = Profile::from_toml_str(
        "queue_limit = 1000000\n[delay]\nmean_ms = 5.0\n[duplicate]\nprobability = 0.03\n[loss]\nmodel = \"random\"\nprobability = 0.1",
    )
    .unwrap();
    let (del, ch) = run(&prof, 1, n, Nanos::from_millis(1));
    let s = ch.stats();
    // Loss first, then duplication of the kept ones.
    let kept = n - s.lost_random;
    rate_ok(s.lost_random, n, 0.1, "loss");
    rate_ok(s.duplicated, kept, 0.03, "duplication");
    assert_eq!(del.iter().filter(|d| d.duplicate).count() as u64, s.duplicated);
    assert_eq!(s.delivered, kept + s.duplicated);
}

/// Reordering (probability P, gap g) sends P/(1+(g−1)P) of packets
/// immediately; with a constant 10 ms delay and 1 ms spacing each of them
/// overtakes packets still in flight, so `reordered` counts exactly them.
#[test]
fn reordering_rate_matches() {
    let n = 100_000;
    for (p, gap) in [(0.1, 1), (0.25, 5)] {
        let prof = Profile::from_toml_str(&format!(
            "queue_limit = 1000000\n[delay]\nmean_ms = 10.0\nfifo = false\n[reorder]\nprobability = {p}\ngap = {gap}"
        ))
        .unwrap();
        let (del, ch) = run(&prof, 2, n, Nanos::from_millis(1));
        let want = prof.reorder.immediate_rate();
        rate_ok(ch.stats().reordered, n, want, "reorder");
        let immediate = del.iter().filter(|d| d.delay() == Nanos::ZERO).count() as u64;
        assert_eq!(immediate, ch.stats().reordered);
    }
}

/// Corrupted copies are exactly those whose CRC-32 fails.
#[test]
fn corruption_rate_matches_and_crc_detects_it() {
    let n = 50_000;
    let prof = Profile::from_toml_str("queue_limit = 1000000\n[corrupt]\nprobability = 0.05").unwrap();
    let mut ch: Channel<Vec<u8>> = Channel::new(&prof, 3).unwrap();
    let (mut detected, mut flagged) = (0u64, 0u64);
    for i in 0..n {
        let mut msg = (i as u32).to_le_bytes().repeat(8);
        let crc = Crc32::checksum(&msg);
        msg.extend_from_slice(&crc.to_le_bytes());
        ch.push(msg, Nanos(i));
        ch.pop_ready(Nanos(i), |d| {
            let (body, tail) = d.payload.split_at(d.payload.len() - 4);
            let bad = Crc32::checksum(body) != u32::from_le_bytes(tail.try_into().unwrap());
            assert_eq!(bad, d.corrupted);
            detected += bad as u64;
            flagged += d.corrupted as u64;
        });
    }
    assert_eq!(detected, ch.stats().corrupted);
    assert_eq!(flagged, detected);
    rate_ok(detected, n, 0.05, "corruption");
}

/// Every single-bit flip of messages of several lengths changes the CRC.
#[test]
fn crc_detects_every_single_bit_flip() {
    for len in [1usize, 7, 32, 100, 1500] {
        let msg: Vec<u8> = (0..len).map(|i| (i * 37 + 11) as u8).collect();
        let c = Crc32::checksum(&msg);
        for bit in 0..len * 8 {
            let mut m = msg.clone();
            m[bit / 8] ^= 1 << (bit % 8);
            assert_ne!(Crc32::checksum(&m), c, "len {len} bit {bit}");
        }
    }
}

/// A burst at 1 Mbit/s with 40 bytes overhead: 1000-byte packets take
/// 8320 µs each and leave back to back.
#[test]
fn rate_serialises_packets() {
    let prof =
        Profile::from_toml_str("[delay]\nmean_ms = 100.0\n[rate]\nbits_per_second = 1000000\noverhead_bytes = 40")
            .unwrap();
    let mut ch: Channel<Vec<u8>> = Channel::new(&prof, 4).unwrap();
    let times: Vec<Nanos> = (0..10)
        .map(|_| match ch.push(vec![0u8; 1000], Nanos::ZERO) {
            PushOutcome::Queued { delivery_time, .. } => delivery_time,
            o => panic!("{o:?}"),
        })
        .collect();
    for (i, t) in times.iter().enumerate() {
        assert_eq!(*t, Nanos::from_micros(8320 * (i as u64 + 1)) + Nanos::from_millis(100));
    }
    // After an idle gap the link is free again.
    let t = ch.push(vec![0u8; 1000], Nanos::from_secs(10));
    assert_eq!(
        t,
        PushOutcome::Queued {
            delivery_time: Nanos::from_secs(10) + Nanos::from_micros(8320) + Nanos::from_millis(100),
            duplicate_delivery_time: None
        }
    );
}

#[test]
fn full_queue_drops() {
    let prof = Profile::from_toml_str("queue_limit = 100\n[delay]\nmean_ms = 1000.0").unwrap();
    let mut ch: Channel<u64> = Channel::new(&prof, 5).unwrap();
    for i in 0..250 {
        let o = ch.push(i, Nanos(i));
        assert_eq!(o.is_queued(), i < 100);
    }
    assert_eq!(ch.stats().dropped_queue_full, 150);
    assert_eq!(ch.in_flight(), 100);
    assert_eq!(ch.pop_ready(Nanos::MAX, |_| {}), 100);
    assert!(ch.push(0, Nanos::from_secs(5)).is_queued());
}

/// normal(1 ms, 1 ms): Φ(−1) = 15.87 % of delays are below 0, raised to 0
/// and counted.
#[test]
fn negative_delays_are_truncated_and_counted() {
    let n = 100_000;
    let p = delay_profile("distribution = \"normal\"\nmean_ms = 1.0\njitter_ms = 1.0\nfifo = false");
    let (del, ch) = run(&p, 6, n, Nanos::from_millis(1));
    rate_ok(ch.stats().delay_truncated, n, 0.158_655_25, "truncation");
    let zero = del.iter().filter(|d| d.delay() == Nanos::ZERO).count() as u64;
    assert_eq!(zero, ch.stats().delay_truncated);
    // With a floor of 0.5 ms, P(delay < 0.5) = Φ(−0.5) = 30.85 %.
    let p = delay_profile("distribution = \"normal\"\nmean_ms = 1.0\njitter_ms = 1.0\nmin_ms = 0.5\nfifo = false");
    let (del, ch) = run(&p, 7, n, Nanos::from_millis(1));
    rate_ok(ch.stats().delay_truncated, n, 0.308_537_5, "truncation at floor");
    assert!(del.iter().all(|d| d.delay() >= Nanos::from_micros(500)));
}

/// The two directions of a link draw independent fates from one seed.
#[test]
fn link_directions_are_independent() {
    use telehand_link_emulator::{Direction, Link};
    let prof = Profile::builtin("wan-lossy").unwrap();
    let mut link: Link<u64> = Link::symmetric(&prof, 9).unwrap();
    let mut a = Vec::new();
    let mut b = Vec::new();
    for i in 0..1000 {
        a.push(link.push(Direction::ToRobot, i, Nanos::from_millis(i)));
        b.push(link.push(Direction::ToOperator, i, Nanos::from_millis(i)));
    }
    assert_ne!(a, b);
    assert!(link.next_delivery_time().is_some());
    let n = link.pop_ready(Direction::ToRobot, Nanos::MAX, |_| {});
    assert_eq!(n as u64, link.channel(Direction::ToRobot).stats().delivered);
}

/// The 5g profile: one-way 20 ms, std 5/√2 ms, so the round trip (sum of
/// the two directions) has mean 40 ms and std 5 ms (within 5 se at N).
#[test]
fn five_g_round_trip_is_40_plus_minus_5() {
    use telehand_link_emulator::{Direction, Link};
    let prof = Profile::builtin("5g").unwrap();
    let mut link: Link<u64> = Link::symmetric(&prof, 10).unwrap();
    let n = 100_000u64;
    // Sparse sends (100 ms apart) so FIFO never holds a packet back.
    let mut fwd = vec![None; n as usize];
    let mut back = vec![None; n as usize];
    for i in 0..n {
        let t = Nanos::from_millis(100 * i);
        link.push(Direction::ToRobot, i, t);
        link.push(Direction::ToOperator, i, t);
        // Pop as time goes (the queue limit is 1000).
        let now = if i + 1 == n { Nanos::MAX } else { t };
        link.pop_ready(Direction::ToRobot, now, |d| fwd[d.id as usize] = Some(d.delay()));
        link.pop_ready(Direction::ToOperator, now, |d| back[d.id as usize] = Some(d.delay()));
    }
    let rtt: Vec<f64> = fwd
        .iter()
        .zip(&back)
        .filter_map(|(a, b)| Some(a.as_ref()?.as_millis_f64() + b.as_ref()?.as_millis_f64()))
        .collect();
    let k = rtt.len() as f64;
    assert!((mean(&rtt) - 40.0).abs() < 5.0 * 5.0 / k.sqrt(), "rtt mean {}", mean(&rtt));
    assert!((std(&rtt) - 5.0).abs() < 5.0 * 5.0 * (2.0 / (4.0 * k)).sqrt(), "rtt std {}", std(&rtt));
    // A round trip is lost when either direction loses: 1 − 0.999² ≈ 0.2 %.
    let lost = n - k as u64;
    let p = 1.0 - 0.999f64 * 0.999;
    let se = (p * (1.0 - p) / n as f64).sqrt();
    assert!((lost as f64 / n as f64 - p).abs() < 5.0 * se, "round trips lost {lost}");
}
