//! netem's known faults, shown on a re-implementation of netem's own
//! algorithm, and fixed in this crate. Tolerances: 5 standard errors at the
//! stated sample size, with the variance inflation of the correlated process.

mod common;

use common::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use telehand_link_emulator::{Channel, Nanos, Profile};

const N: u64 = 100_000;

/// netem's `get_crandom`: next = (1−ρ)·U + ρ·last (sch_netem.c, in 32-bit
/// fixed point there; in floating point here).
struct NetemCorrelated {
    rho: f64,
    last: f64,
}

impl NetemCorrelated {
    fn next(&mut self, rng: &mut ChaCha8Rng) -> f64 {
        let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        self.last = (1.0 - self.rho) * u + self.rho * self.last;
        self.last
    }
}

/// Fault 1 (delay): netem's blend narrows a uniform jitter of ±5 ms to a
/// std of 58 % of the configured one at ρ = 0.5; ours keeps it.
#[test]
fn correlated_delay_keeps_its_distribution() {
    let (mean_ms, jitter_ms, rho) = (20.0, 5.0, 0.5);
    let want_std = jitter_ms / 3f64.sqrt();
    // netem: uniform delay = mean + jitter·(2u − 1) with u the blended value.
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut c = NetemCorrelated { rho, last: 0.5 };
    let netem: Vec<f64> = (0..N).map(|_| mean_ms + jitter_ms * (2.0 * c.next(&mut rng) - 1.0)).collect();
    let ratio = std(&netem) / want_std;
    let theory = ((1.0 - rho) / (1.0 + rho)).sqrt();
    assert!((ratio - theory).abs() < 0.02, "netem std ratio {ratio}, theory {theory}");
    // Ours: same configuration.
    let p = delay_profile(&format!(
        "distribution = \"uniform\"\nmean_ms = {mean_ms}\njitter_ms = {jitter_ms}\ncorrelation = {rho}\nfifo = false"
    ));
    let (del, _) = run(&p, 2, N, Nanos::from_millis(1));
    let d = delays_by_id(&del);
    let v = 3.0; // (1+ρ)/(1−ρ)
    let n = N as f64;
    // Uniform kurtosis 1.8.
    let tol_std = 5.0 * want_std * (0.8f64 / (4.0 * n)).sqrt() * f64::sqrt(v);
    assert!((std(&d) - want_std).abs() < tol_std, "ours std {} vs {want_std}", std(&d));
    assert!((mean(&d) - mean_ms).abs() < 5.0 * want_std / n.sqrt() * f64::sqrt(v));
    // Uniform marginal: a histogram of 10 bins is flat (each 10 % ± 5 se).
    let mut bins = [0u64; 10];
    for x in &d {
        let b = (((x - (mean_ms - jitter_ms)) / (2.0 * jitter_ms)) * 10.0).floor() as usize;
        bins[b.min(9)] += 1;
    }
    for b in bins {
        let f = b as f64 / n;
        assert!((f - 0.1).abs() < 5.0 * (0.09 / n * v).sqrt(), "bin fraction {f}");
    }
    assert!((lag1(&d) - rho).abs() < 0.02, "lag-1 {}", lag1(&d));
}

/// Fault 1 (loss): netem's correlated loss of p = 1 % with ρ = 0.5 loses
/// far fewer than 1 % (the blend rarely falls below p); ours loses 1 %,
/// with lag-1 correlation 0.5 and mean burst 1/((1−p)(1−ρ)).
#[test]
fn correlated_loss_keeps_its_rate() {
    let (p, rho) = (0.01, 0.5);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut c = NetemCorrelated { rho, last: 0.5 };
    let n = 400_000u64;
    let netem_lost = (0..n).filter(|_| c.next(&mut rng) < p).count() as f64 / n as f64;
    assert!(netem_lost < 0.5 * p, "netem's blend loses {netem_lost}");

    let prof = Profile::from_toml_str(&format!(
        "queue_limit = 1000000\n[loss]\nmodel = \"random\"\nprobability = {p}\ncorrelation = {rho}"
    ))
    .unwrap();
    let mut ch: Channel<u64> = Channel::new(&prof, 4).unwrap();
    let lost: Vec<bool> = (0..n).map(|i| !ch.push(i, Nanos(i)).is_queued()).collect();
    let rate = lost.iter().filter(|&&l| l).count() as f64 / n as f64;
    let v = (1.0 + rho) / (1.0 - rho);
    let se = (p * (1.0 - p) / n as f64 * v).sqrt();
    assert!((rate - p).abs() < 5.0 * se, "rate {rate} vs {p}");
    let x: Vec<f64> = lost.iter().map(|&l| l as u8 as f64).collect();
    assert!((lag1(&x) - rho).abs() < 0.03, "lag-1 {}", lag1(&x));
    let bursts = runs(&lost);
    let m = mean(&bursts);
    let want = 1.0 / ((1.0 - p) * (1.0 - rho));
    let q = 1.0 - 1.0 / want; // geometric continuation probability
    let se = q.sqrt() / (1.0 - q) / (bursts.len() as f64).sqrt();
    assert!((m - want).abs() < 5.0 * se, "mean burst {m} vs {want}");
}

/// Lengths of the runs of `true`.
fn runs(x: &[bool]) -> Vec<f64> {
    let mut out = Vec::new();
    let mut r = 0u64;
    for &b in x {
        if b {
            r += 1;
        } else if r > 0 {
            out.push(r as f64);
            r = 0;
        }
    }
    out
}

/// Fault 2: with jitter much larger than the send interval, FIFO delivers
/// in send order (never a packet before one sent earlier), duplicates
/// included; without FIFO the same jitter reorders (netem's behaviour).
#[test]
fn fifo_never_reorders() {
    let toml = "queue_limit = 1000000\n[delay]\ndistribution = \"normal\"\nmean_ms = 20.0\njitter_ms = 10.0\nfifo = true\n[duplicate]\nprobability = 0.05\n[loss]\nmodel = \"random\"\nprobability = 0.01";
    let prof = Profile::from_toml_str(toml).unwrap();
    let (del, ch) = run(&prof, 5, N, Nanos::from_millis(1));
    assert_eq!(ch.stats().reordered, 0);
    for w in del.windows(2) {
        assert!(w[0].id <= w[1].id, "id {} delivered before {}", w[1].id, w[0].id);
        assert!(w[0].delivery_time <= w[1].delivery_time);
    }
    assert!(ch.stats().duplicated > 0);
}

#[test]
fn jitter_reorders_without_fifo() {
    let p = delay_profile("distribution = \"normal\"\nmean_ms = 20.0\njitter_ms = 10.0\nfifo = false");
    let (del, ch) = run(&p, 6, 10_000, Nanos::from_millis(1));
    assert!(ch.stats().reordered > 1000, "{}", ch.stats().reordered);
    let inversions = del.windows(2).filter(|w| w[0].id > w[1].id).count();
    assert!(inversions > 1000);
}

fn gilbert_elliott(p: f64, r: f64, h1: f64, k1: f64, seed: u64, n: u64) -> (Vec<bool>, Channel<u64>) {
    let prof = Profile::from_toml_str(&format!(
        "queue_limit = 1000000\n[loss]\nmodel = \"gilbert-elliott\"\np = {p}\nr = {r}\none_minus_h = {h1}\none_minus_k = {k1}"
    ))
    .unwrap();
    let mut ch: Channel<u64> = Channel::new(&prof, seed).unwrap();
    let lost = (0..n).map(|i| !ch.push(i, Nanos(i)).is_queued()).collect();
    (lost, ch)
}

/// Fault 3: the loss rate is (p(1−h) + r(1−k))/(p+r) for several settings.
/// Tolerance: 5 standard errors of a binomial rate inflated by the state
/// chain's (1+λ)/(1−λ), λ = 1−p−r (conservative for the loss indicator).
#[test]
fn gilbert_elliott_loss_rate() {
    let n = 400_000u64;
    for (i, &(p, r, h1, k1)) in
        [(0.01, 0.3, 0.5, 0.001), (0.05, 0.5, 1.0, 0.0), (0.1, 0.2, 0.8, 0.05), (0.3, 0.7, 0.3, 0.3)].iter().enumerate()
    {
        let (lost, ch) = gilbert_elliott(p, r, h1, k1, 10 + i as u64, n);
        let want = (p * h1 + r * k1) / (p + r);
        let rate = lost.iter().filter(|&&l| l).count() as f64 / n as f64;
        let lambda = 1.0 - p - r;
        let v = (1.0 + lambda) / (1.0 - lambda);
        let se = (want * (1.0 - want) / n as f64 * v).sqrt();
        assert!((rate - want).abs() < 5.0 * se, "GE({p},{r},{h1},{k1}): {rate} vs {want}");
        let s = ch.stats();
        assert_eq!(s.lost_random + s.lost_burst, lost.iter().filter(|&&l| l).count() as u64);
        // Bad-state losses: n·p/(p+r)·(1−h).
        let want_burst = p / (p + r) * h1;
        let got_burst = s.lost_burst as f64 / n as f64;
        assert!((got_burst - want_burst).abs() < 5.0 * se, "burst share {got_burst} vs {want_burst}");
    }
}

/// Fault 3: with 1−h = 1 and 1−k = 0 each loss burst is one bad-state
/// sojourn: geometric with mean 1/r (P(L = 1) = r, P(L = 2) = r(1−r)); the
/// gaps are good-state sojourns with mean 1/p.
#[test]
fn gilbert_elliott_burst_lengths() {
    let (p, r) = (0.02, 0.25);
    let n = 1_000_000u64;
    let (lost, _) = gilbert_elliott(p, r, 1.0, 0.0, 20, n);
    let bursts = runs(&lost);
    let k = bursts.len() as f64;
    let m = mean(&bursts);
    let se = (1.0 - r).sqrt() / r / k.sqrt();
    assert!((m - 1.0 / r).abs() < 5.0 * se, "mean burst {m} vs {}", 1.0 / r);
    for (len, want) in [(1.0, r), (2.0, r * (1.0 - r)), (3.0, r * (1.0 - r) * (1.0 - r))] {
        let f = bursts.iter().filter(|&&b| b == len).count() as f64 / k;
        assert!((f - want).abs() < 5.0 * (want * (1.0 - want) / k).sqrt(), "P(L={len}) {f} vs {want}");
    }
    let kept: Vec<bool> = lost.iter().map(|l| !l).collect();
    let gaps = runs(&kept);
    let se = (1.0 - p).sqrt() / p / (gaps.len() as f64).sqrt();
    assert!((mean(&gaps) - 1.0 / p).abs() < 5.0 * se, "mean gap {}", mean(&gaps));
}
