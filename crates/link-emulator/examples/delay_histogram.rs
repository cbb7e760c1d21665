//! Histogram of a profile's one-way delays as a self-contained SVG.
//!
//! ```text
//! cargo run -p telehand-link-emulator --release --example delay_histogram -- \
//!     --profile 5g --packets 100000 --out docs/link-emulator-5g-histogram.svg
//! ```
//!
//! Sends `--packets` messages 10 ms apart (the paper's 100 Hz glove rate),
//! plots the measured delays, overlays the configured distribution's
//! density (estimated from 10⁶ fresh samples of the same profile with FIFO
//! off, i.e. the sampled delays before FIFO holds any packet back) and
//! prints mean, std, p50 and p99.

use std::fmt::Write as _;

use telehand_link_emulator::{Channel, Nanos, Profile};

fn arg(args: &[String], name: &str, default: &str) -> String {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned().unwrap_or_else(|| default.to_string())
}

fn delays(p: &Profile, seed: u64, n: u64) -> Vec<f64> {
    let mut ch: Channel<Vec<u8>> = Channel::new(p, seed).expect("valid profile");
    let mut out = Vec::with_capacity(n as usize);
    for i in 0..n {
        let t = Nanos::from_millis(10 * i);
        ch.push(vec![0u8; 64], t);
        ch.pop_ready(t, |d| out.push(d.delay().as_millis_f64()));
    }
    ch.pop_ready(Nanos::MAX, |d| out.push(d.delay().as_millis_f64()));
    out
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = arg(&args, "--profile", "5g");
    let n: u64 = arg(&args, "--packets", "100000").parse().expect("--packets N");
    let out = arg(&args, "--out", &format!("link-emulator-{name}-histogram.svg"));
    let seed: u64 = arg(&args, "--seed", "1").parse().expect("--seed N");
    let profile = match Profile::by_name_or_path(&name) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    let mut d = delays(&profile, seed, n);
    let mut reference = profile.clone();
    reference.delay.fifo = false;
    reference.reorder = Default::default();
    reference.queue_limit = 1_000_000;
    let mut r = delays(&reference, seed + 1, 1_000_000);
    d.sort_by(f64::total_cmp);
    r.sort_by(f64::total_cmp);
    let k = d.len() as f64;
    let mean = d.iter().sum::<f64>() / k;
    let std = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
    let q = |p: f64| d[((p * (k - 1.0)).round() as usize).min(d.len() - 1)];
    let (p50, p99) = (q(0.5), q(0.99));
    println!(
        "profile {name}: {} of {n} delivered; one-way delay mean {mean:.3} ms, std {std:.3} ms, p50 {p50:.3} ms, p99 {p99:.3} ms, min {:.3}, max {:.3}",
        d.len(),
        d[0],
        d[d.len() - 1]
    );

    // Bins over [p0.05 %, p99.95 %] of the reference, padded.
    let lo = r[r.len() / 2000].min(d[0]);
    let hi = r[r.len() - r.len() / 2000 - 1].max(q(0.9995));
    let span = (hi - lo).max(1e-3);
    let (lo, hi) = ((lo - 0.05 * span).max(0.0), hi + 0.05 * span);
    let bins = 80usize;
    let w = (hi - lo) / bins as f64;
    let hist = |v: &[f64]| {
        let mut h = vec![0f64; bins];
        for &x in v {
            let b = ((x - lo) / w).floor();
            if b >= 0.0 && (b as usize) < bins {
                h[b as usize] += 1.0;
            }
        }
        h.iter().map(|c| c / (v.len() as f64 * w)).collect::<Vec<f64>>()
    };
    let (hd, hr) = (hist(&d), hist(&r));
    let ymax = hd.iter().chain(&hr).cloned().fold(0.0, f64::max) * 1.1;

    let (width, height) = (800.0, 500.0);
    let (ml, mr, mt, mb) = (70.0, 20.0, 50.0, 60.0);
    let pw = width - ml - mr;
    let ph = height - mt - mb;
    let sx = |x: f64| ml + (x - lo) / (hi - lo) * pw;
    let sy = |y: f64| mt + ph - y / ymax * ph;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="22" text-anchor="middle" font-size="15">One-way delay, profile `{name}` ({} packets at 100 Hz, seed {seed})</text>"#,
        width / 2.0,
        d.len()
    );
    for (i, &h) in hd.iter().enumerate() {
        let x0 = sx(lo + i as f64 * w);
        let _ = writeln!(
            s,
            r##"<rect x="{x0:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="#6a9fd8" stroke="#3d6fa8" stroke-width="0.5"/>"##,
            sy(h),
            pw / bins as f64,
            mt + ph - sy(h)
        );
    }
    let mut path = String::new();
    for (i, &h) in hr.iter().enumerate() {
        let x = sx(lo + (i as f64 + 0.5) * w);
        let _ = write!(path, "{}{x:.2},{:.2} ", if i == 0 { "M" } else { "L" }, sy(h));
    }
    let _ = writeln!(s, r##"<path d="{path}" fill="none" stroke="#d62728" stroke-width="2"/>"##);
    // Axes and ticks.
    let _ = writeln!(
        s,
        r#"<line x1="{ml}" y1="{}" x2="{}" y2="{}" stroke="black"/><line x1="{ml}" y1="{mt}" x2="{ml}" y2="{}" stroke="black"/>"#,
        mt + ph,
        ml + pw,
        mt + ph,
        mt + ph
    );
    let step = nice_step((hi - lo) / 8.0);
    let mut t = (lo / step).ceil() * step;
    while t <= hi {
        let x = sx(t);
        let _ = writeln!(
            s,
            r#"<line x1="{x:.2}" y1="{}" x2="{x:.2}" y2="{}" stroke="black"/><text x="{x:.2}" y="{}" text-anchor="middle">{}</text>"#,
            mt + ph,
            mt + ph + 5.0,
            mt + ph + 18.0,
            fmt_tick(t, step)
        );
        t += step;
    }
    let ystep = nice_step(ymax / 6.0);
    let mut t = 0.0;
    while t <= ymax {
        let y = sy(t);
        let _ = writeln!(
            s,
            r#"<line x1="{}" y1="{y:.2}" x2="{ml}" y2="{y:.2}" stroke="black"/><text x="{}" y="{:.2}" text-anchor="end">{}</text>"#,
            ml - 5.0,
            ml - 8.0,
            y + 4.0,
            fmt_tick(t, ystep)
        );
        t += ystep;
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">one-way delay (ms)</text>"#,
        ml + pw / 2.0,
        height - 15.0
    );
    let _ = writeln!(
        s,
        r#"<text transform="translate(18 {}) rotate(-90)" text-anchor="middle">density (1/ms)</text>"#,
        mt + ph / 2.0
    );
    // Legend and summary.
    let lx = ml + pw - 330.0;
    let _ = writeln!(
        s,
        r##"<rect x="{lx}" y="{}" width="14" height="10" fill="#6a9fd8"/><text x="{}" y="{}">measured (delivered, FIFO as configured)</text>"##,
        mt + 5.0,
        lx + 20.0,
        mt + 14.0
    );
    let _ = writeln!(
        s,
        r##"<line x1="{lx}" y1="{}" x2="{}" y2="{}" stroke="#d62728" stroke-width="2"/><text x="{}" y="{}">configured: {} {} ± {} ms (no FIFO)</text>"##,
        mt + 27.0,
        lx + 14.0,
        mt + 27.0,
        lx + 20.0,
        mt + 31.0,
        profile.delay.distribution.name(),
        profile.delay.mean_ms,
        (profile.delay.jitter_ms * 1000.0).round() / 1000.0
    );
    for (i, line) in [
        format!("mean {mean:.3} ms"),
        format!("std {std:.3} ms"),
        format!("p50 {p50:.3} ms"),
        format!("p99 {p99:.3} ms"),
    ]
    .iter()
    .enumerate()
    {
        let _ = writeln!(s, r#"<text x="{}" y="{}">{line}</text>"#, ml + 12.0, mt + 14.0 + 16.0 * i as f64);
    }
    s.push_str("</svg>\n");
    if let Some(dir) = std::path::Path::new(&out).parent()
        && !dir.as_os_str().is_empty()
    {
        std::fs::create_dir_all(dir).expect("create output directory");
    }
    std::fs::write(&out, s).expect("write SVG");
    println!("wrote {out}");
}

fn nice_step(raw: f64) -> f64 {
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    mag * if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    }
}

fn fmt_tick(v: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}
