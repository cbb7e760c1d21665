//! How fast the supervisor replaces a killed stage: `teleopd run` (the
//! default configuration, its own shared-memory namespace), each of the
//! slave, link, master and recorder killed with SIGKILL in turn, `ROUNDS`
//! times (default 2), and the time from the kill until the stage's new
//! process exists (the test `daemon.rs` only checks that it comes back).
//! The supervisor polls its stages every 50 ms, so that is the scale.
//!
//! `cargo bench -p teleopd --bench restart` (`ROUNDS=5` for more kills; a
//! stage is restarted at most 5 times per run, so ROUNDS is capped at 5).

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use teleopd::config::Config;

/// The processes of `stage` whose command line names `dir` (the run's
/// configuration lives there, so no other daemon's stage is counted).
fn pids_of(stage: &str, dir: &Path) -> Vec<i32> {
    let dir = dir.to_string_lossy();
    let mut out = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<i32>() else { continue };
        let Ok(cmd) = std::fs::read(entry.path().join("cmdline")) else { continue };
        let args: Vec<String> = cmd.split(|b| *b == 0).map(|a| String::from_utf8_lossy(a).into_owned()).collect();
        if args.iter().any(|a| a == stage) && args.iter().any(|a| a.contains(&*dir)) {
            out.push(pid);
        }
    }
    out
}

/// Polls every millisecond for a process of `stage` other than `not`.
fn wait_for(stage: &str, dir: &Path, not: Option<i32>, limit: Duration) -> Option<i32> {
    let start = Instant::now();
    while start.elapsed() < limit {
        if let Some(p) = pids_of(stage, dir).into_iter().find(|p| Some(*p) != not) {
            return Some(p);
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    None
}

fn main() {
    let rounds: usize = std::env::var("ROUNDS").ok().and_then(|v| v.parse().ok()).unwrap_or(2).clamp(1, 5);
    let stages = ["slave", "link", "master", "record"];
    let dir = tempfile::tempdir().unwrap();
    let mut c = Config::default();
    // Long enough for every kill (1 s apart) and a margin; stopped below.
    c.run.duration_s = 10.0 + 1.2 * (rounds * stages.len()) as f64;
    c.run.ipc_namespace = "bench_restart".into();
    c.run.out_dir = dir.path().join("out").display().to_string();
    let config = dir.path().join("teleopd.toml");
    std::fs::write(&config, toml::to_string(&c).unwrap()).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_teleopd"))
        .arg("--config")
        .arg(&config)
        .arg("run")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_secs(2));
    let mut took: Vec<(&str, f64)> = Vec::new();
    for _ in 0..rounds {
        for stage in stages {
            let victim = wait_for(stage, dir.path(), None, Duration::from_secs(20)).expect("stage running");
            std::thread::sleep(Duration::from_millis(1000));
            let kill = Instant::now();
            unsafe { libc::kill(victim, libc::SIGKILL) };
            let new = wait_for(stage, dir.path(), Some(victim), Duration::from_secs(20));
            let ms = kill.elapsed().as_secs_f64() * 1e3;
            assert!(new.is_some(), "{stage} was not restarted");
            took.push((stage, ms));
        }
    }
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let _ = child.wait();
    println!("kill -9 to the stage's new process ({rounds} kill(s) per stage; the supervisor polls every 50 ms):");
    for stage in stages {
        let mut t: Vec<f64> = took.iter().filter(|(s, _)| *s == stage).map(|(_, ms)| *ms).collect();
        t.sort_by(f64::total_cmp);
        println!(
            "  {stage:<7} min {:>6.1} ms   median {:>6.1} ms   max {:>6.1} ms",
            t[0],
            t[t.len() / 2],
            t[t.len() - 1]
        );
    }
}
