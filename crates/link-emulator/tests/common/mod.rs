//! Helpers shared by the integration tests.
#![allow(dead_code)]

use telehand_link_emulator::{Channel, Delivered, Nanos, Profile};

/// Pushes `n` messages (payload = id) spaced `spacing` apart, pops as time
/// goes, drains at the end; returns the deliveries in delivery order.
pub fn run(profile: &Profile, seed: u64, n: u64, spacing: Nanos) -> (Vec<Delivered<u64>>, Channel<u64>) {
    let mut ch: Channel<u64> = Channel::new(profile, seed).expect("valid profile");
    let mut out = Vec::with_capacity(n as usize + n as usize / 8);
    for i in 0..n {
        let now = Nanos(spacing.0 * i);
        ch.push(i, now);
        ch.pop_ready(now, |d| out.push(d));
    }
    ch.pop_ready(Nanos::MAX, |d| out.push(d));
    (out, ch)
}

/// Delays in ms of the original copies, in send order (lost ones skipped).
pub fn delays_by_id(deliveries: &[Delivered<u64>]) -> Vec<f64> {
    let mut v: Vec<(u64, f64)> =
        deliveries.iter().filter(|d| !d.duplicate).map(|d| (d.id, d.delay().as_millis_f64())).collect();
    v.sort_by_key(|x| x.0);
    v.into_iter().map(|x| x.1).collect()
}

pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

pub fn std(x: &[f64]) -> f64 {
    let m = mean(x);
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

/// Lag-1 Pearson autocorrelation.
pub fn lag1(x: &[f64]) -> f64 {
    let m = mean(x);
    let var: f64 = x.iter().map(|v| (v - m) * (v - m)).sum();
    let cov: f64 = x.windows(2).map(|w| (w[0] - m) * (w[1] - m)).sum();
    cov / var
}

/// Empirical quantile (linear interpolation) of sorted data.
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    let h = p * (sorted.len() - 1) as f64;
    let i = (h.floor() as usize).min(sorted.len() - 2);
    sorted[i] + (h - i as f64) * (sorted[i + 1] - sorted[i])
}

/// A profile with the given delay section and nothing else (no loss, big queue).
pub fn delay_profile(delay_toml: &str) -> Profile {
    Profile::from_toml_str(&format!("name = \"test\"\nqueue_limit = 1000000\n[delay]\n{delay_toml}"))
        .expect("valid test profile")
}
