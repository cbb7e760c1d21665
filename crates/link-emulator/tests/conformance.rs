//! Statistical conformance of the delay distributions, written once and run
//! against every distribution, with and without correlation.
//!
//! Each case draws N = 100 000 delays (fixed seed) and compares with the
//! configured distribution, computed here independently of the crate:
//! - mean: within 5 standard errors, σ/√N·√V;
//! - standard deviation: within 5 standard errors, σ·√((κ−1)/(4N))·√V
//!   (κ the kurtosis);
//! - percentiles 1, 10, 25, 50, 75, 90, 95, 99 %: within 5 standard errors,
//!   √(p(1−p)/N)·Q′(p)·√V (Q′ by finite difference), plus 1 µs;
//! - lag-1 correlation: within 0.02 of the requested one (its standard
//!   error at N = 100 000 is below 0.004).
//!
//! V is the variance inflation of an AR(1) sequence, (1+ρ)/(1−ρ) (3 at
//! ρ = 0.5, 1 without correlation). 5 standard errors make a false failure
//! rarer than 10⁻⁶ per check, while a bias of a few percent of σ fails.

mod common;

use common::*;
use telehand_link_emulator::Nanos;

const N: u64 = 100_000;

/// Reference standard normal quantile by bisection on Φ = erfc (independent
/// of the crate's rational approximation).
fn ref_normal_quantile(u: f64) -> f64 {
    let (mut lo, mut hi) = (-12.0f64, 12.0f64);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if 0.5 * libm::erfc(-mid / 2f64.sqrt()) < u {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn ref_pareto(u: f64) -> f64 {
    // iproute2 netem/pareto.c: (U^(-1/3) - 1.5) * 4/3, saturated at 32767/8192 ≈ 4.
    (((1.0 - u).powf(-1.0 / 3.0) - 1.5) * 4.0 / 3.0).min(4.0)
}

struct Case {
    name: &'static str,
    toml: String,
    /// Reference quantile function of the delay in ms.
    q: Box<dyn Fn(f64) -> f64>,
}

fn empirical_samples() -> Vec<f64> {
    // A skewed "measured" set: 5 + 30·t³ for t on a grid, shuffled order
    // does not matter (the empirical distribution sorts).
    (0..200).map(|i| 5.0 + 30.0 * (i as f64 / 199.0).powi(3)).collect()
}

fn cases(correlation: f64) -> Vec<Case> {
    let c = correlation;
    let emp = empirical_samples();
    let emp_list = emp.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(", ");
    let mut sorted = emp.clone();
    sorted.sort_by(f64::total_cmp);
    vec![
        Case {
            name: "uniform",
            toml: format!(
                "distribution = \"uniform\"\nmean_ms = 20.0\njitter_ms = 5.0\ncorrelation = {c}\nfifo = false"
            ),
            q: Box::new(|u| 20.0 + 5.0 * (2.0 * u - 1.0)),
        },
        Case {
            name: "normal",
            toml: format!(
                "distribution = \"normal\"\nmean_ms = 20.0\njitter_ms = 3.5355339\ncorrelation = {c}\nfifo = false"
            ),
            q: Box::new(|u| 20.0 + 3.5355339 * ref_normal_quantile(u)),
        },
        Case {
            name: "pareto",
            toml: format!(
                "distribution = \"pareto\"\nmean_ms = 50.0\njitter_ms = 10.0\ncorrelation = {c}\nfifo = false"
            ),
            q: Box::new(|u| 50.0 + 10.0 * ref_pareto(u)),
        },
        Case {
            name: "paretonormal",
            toml: format!(
                "distribution = \"paretonormal\"\nmean_ms = 50.0\njitter_ms = 10.0\ncorrelation = {c}\nfifo = false"
            ),
            q: Box::new(|u| 50.0 + 10.0 * (0.25 * ref_normal_quantile(u) + 0.75 * ref_pareto(u)).clamp(-4.0, 4.0)),
        },
        Case {
            name: "empirical",
            toml: format!("distribution = \"empirical\"\nsamples_ms = [{emp_list}]\ncorrelation = {c}\nfifo = false"),
            q: Box::new(move |u| quantile(&sorted, u)),
        },
    ]
}

/// Mean, std and kurtosis of a quantile function, by the midpoint rule.
fn moments(q: &dyn Fn(f64) -> f64) -> (f64, f64, f64) {
    let m = 200_000;
    let xs: Vec<f64> = (0..m).map(|i| q((i as f64 + 0.5) / m as f64)).collect();
    let mean = xs.iter().sum::<f64>() / m as f64;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / m as f64;
    let m4 = xs.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / m as f64;
    (mean, var.sqrt(), m4 / (var * var))
}

fn check_case(case: &Case, correlation: f64, seed: u64) {
    let profile = delay_profile(&case.toml);
    // 1 ms spacing; fifo = false so the delays are the sampled ones.
    let (del, ch) = run(&profile, seed, N, Nanos::from_millis(1));
    let d = delays_by_id(&del);
    assert_eq!(d.len() as u64, N, "{}: nothing may be lost", case.name);
    assert_eq!(ch.stats().delay_truncated, 0, "{}: no truncation expected", case.name);
    let (mu, sigma, kurt) = moments(&*case.q);
    let n = N as f64;
    let v = (1.0 + correlation) / (1.0 - correlation);
    let got_mean = mean(&d);
    let tol = 5.0 * sigma / n.sqrt() * v.sqrt();
    assert!((got_mean - mu).abs() < tol, "{} ρ={correlation}: mean {got_mean} vs {mu} (tol {tol})", case.name);
    let got_std = std(&d);
    let tol = 5.0 * sigma * ((kurt - 1.0) / (4.0 * n)).sqrt() * v.sqrt();
    assert!((got_std - sigma).abs() < tol, "{} ρ={correlation}: std {got_std} vs {sigma} (tol {tol})", case.name);
    let mut sorted = d.clone();
    sorted.sort_by(f64::total_cmp);
    for p in [0.01, 0.1, 0.25, 0.5, 0.75, 0.9, 0.95, 0.99] {
        let want = (case.q)(p);
        let h = 0.002;
        let slope = ((case.q)(p + h) - (case.q)(p - h)) / (2.0 * h);
        let tol = 5.0 * (p * (1.0 - p) / n).sqrt() * slope * v.sqrt() + 1e-3;
        let got = quantile(&sorted, p);
        assert!((got - want).abs() < tol, "{} ρ={correlation}: p{} {got} vs {want} (tol {tol})", case.name, p * 100.0);
    }
    let r = lag1(&d);
    assert!((r - correlation).abs() < 0.02, "{} ρ={correlation}: lag-1 correlation {r}", case.name);
    // The channel's running statistics agree with the collected delays.
    let s = ch.stats().delay;
    assert!((s.mean_ms() - got_mean).abs() < 1e-6);
    assert!((s.std_ms() - got_std).abs() < 1e-6);
}

#[test]
fn every_distribution_conforms_without_correlation() {
    for (i, case) in cases(0.0).iter().enumerate() {
        check_case(case, 0.0, 100 + i as u64);
    }
}

#[test]
fn every_distribution_conforms_with_correlation_half() {
    for (i, case) in cases(0.5).iter().enumerate() {
        check_case(case, 0.5, 200 + i as u64);
    }
}

/// The reference quantile functions themselves against closed forms.
#[test]
fn reference_moments_match_closed_forms() {
    let (m, s, _) = moments(&|u| 2.0 * u - 1.0);
    assert!(m.abs() < 1e-9 && (s - 1.0 / 3f64.sqrt()).abs() < 1e-6);
    let (m, s, k) = moments(&ref_normal_quantile);
    assert!(m.abs() < 1e-9 && (s - 1.0).abs() < 1e-3 && (k - 3.0).abs() < 0.02, "{m} {s} {k}");
    // Pareto shape 3 capped at c = 4.5: E = -2/(3c²), E[Q²] = 16/9·(3/4 − 2/c + 3/(2c²)).
    let c = 4.5f64;
    let e1 = -2.0 / (3.0 * c * c);
    let e2 = 16.0 / 9.0 * (0.75 - 2.0 / c + 1.5 / (c * c));
    let (m, s, _) = moments(&ref_pareto);
    assert!((m - e1).abs() < 1e-4, "{m} vs {e1}");
    assert!((s - (e2 - e1 * e1).sqrt()).abs() < 1e-4, "{s}");
}

/// A trace is replayed in order and loops.
#[test]
fn trace_replays_in_order_and_loops() {
    let profile = delay_profile("distribution = \"trace\"\nsamples_ms = [5.0, 1.0, 3.0]\nfifo = false");
    let (del, _) = run(&profile, 1, 7, Nanos::from_millis(100));
    let d = delays_by_id(&del);
    assert_eq!(d, vec![5.0, 1.0, 3.0, 5.0, 1.0, 3.0, 5.0]);
}
