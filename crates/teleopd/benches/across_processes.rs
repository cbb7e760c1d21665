//! Glove sample to intent applied at the slave, across the real processes:
//! `teleopd run` (supervisor, master, link, slave, recorder, each its own
//! process over iceoryx2) for 10 s with the `ideal` link (no emulated
//! delay: what the process boundaries and loops cost), the same with the
//! link and slave spinning (`run.wait = "spin"`), and the `5g` link, all in
//! one run, for comparison with the delay the network adds.
//! The figures are the stages' own, read back from the run's MCAP
//! recording (the last `StageStats` of each stage, over its last 1000
//! samples: the whole run at 100 Hz).
//!
//! `cargo bench -p teleopd --bench across_processes` (`DURATION_S=30` runs longer).

use std::path::Path;
use std::process::Command;

use telehand_msgs::{StageId, StageStats, services};

fn run(link: &str, wait: &str, seconds: f64, dir: &Path) -> [StageStats; 3] {
    let overlay = format!(
        "[run]\nipc_namespace = \"bench_across_{link}_{wait}\"\nduration_s = {seconds:.1}\nwait = \"{wait}\"\n\n\
         [link]\nto_robot = \"{link}\"\nto_operator = \"{link}\"\n"
    );
    let name = format!("{link}-{wait}");
    let config = dir.join(format!("{name}.toml"));
    std::fs::write(&config, overlay).unwrap();
    let out = dir.join(&name);
    let status = Command::new(env!("CARGO_BIN_EXE_teleopd"))
        .arg("--config")
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .arg("run")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(status.success(), "teleopd run with the {link} link: {status}");
    let stats = teleopd::recorder::read_topic::<StageStats>(&out.join("teleopd.mcap"), services::STAGE_STATS).unwrap();
    let last = |id: StageId| {
        stats.iter().rev().map(|(_, s)| *s).find(|s| s.stage == id as u32).unwrap_or_else(|| panic!("no {id:?} stats"))
    };
    [last(StageId::Master), last(StageId::Link), last(StageId::Slave)]
}

fn main() {
    // `cargo bench` passes `--bench`; nothing here takes arguments.
    let seconds: f64 = std::env::var("DURATION_S").ok().and_then(|v| v.parse().ok()).unwrap_or(10.0);
    let dir = tempfile::tempdir().unwrap();
    let mut applied = Vec::new();
    for (link, wait) in [("ideal", "event"), ("ideal", "spin"), ("5g", "event")] {
        let [master, link_stats, slave] = run(link, wait, seconds, dir.path());
        println!(
            "{:<12} glove → intent applied at the slave  p50 {:>9.1} µs   p99 {:>9.1} µs   \
             (link model's own delay p99 {:.1} µs; master step mean {:.1} µs, max {:.1} µs; {} intents)",
            format!("{link}, {wait}"),
            slave.latency_p50_ms * 1e3,
            slave.latency_p99_ms * 1e3,
            link_stats.latency_p99_ms * 1e3,
            master.mean_step_ns * 1e-3,
            master.max_step_ns * 1e-3,
            master.iterations,
        );
        applied.push((slave.latency_p50_ms, slave.latency_p99_ms, link_stats.latency_p99_ms));
    }
    let (ideal, spin, fiveg) = (applied[0], applied[1], applied[2]);
    println!("ratio p50 spin / event (ideal link): {:.2}", spin.0 / ideal.0);
    println!(
        "ratio p99 ideal / 5g: {:.3}   (the processes' share of the glove-to-robot delay over 5G)",
        ideal.1 / fiveg.1
    );
    println!(
        "5g p99 beyond its link model's own: {:.1} µs   (ideal p99: {:.1} µs)",
        (fiveg.1 - fiveg.2) * 1e3,
        ideal.1 * 1e3
    );
}
