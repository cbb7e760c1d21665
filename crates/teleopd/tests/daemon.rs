//! The real multi-process daemon: a run that completes, SIGINT, a stage
//! that is killed and restarted, and a start-up handshake that loses no
//! sample. Each test runs its own daemon in its own shared-memory
//! namespace; the MCAP files are read back with the mcap crate's reader.
//! A watchdog kills a daemon that does not finish.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use telehand_msgs::{GloveSample, HandState, Intent, services};
use teleopd::config::{Config, DEFAULT_TOML};
use teleopd::recorder::read_topic;

/// The daemons of these tests run one at a time: each is five real-time
/// processes, and two cores shared by several would miss most deadlines.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

fn write_config(dir: &Path, namespace: &str, duration: f64) -> PathBuf {
    let mut c = Config::default();
    c.run.duration_s = duration;
    c.run.ipc_namespace = namespace.into();
    c.run.out_dir = dir.join("out").display().to_string();
    let path = dir.join("teleopd.toml");
    std::fs::write(&path, toml::to_string(&c).unwrap()).unwrap();
    path
}

fn start(config: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_teleopd"))
        .arg("--config")
        .arg(config)
        .arg("run")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits for the daemon with a watchdog; returns its exit code.
fn wait(mut child: Child, limit: Duration) -> i32 {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status.code().unwrap_or(-1);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("daemon did not finish within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn pids_of(stage: &str, config: &Path) -> Vec<i32> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<i32>() else { continue };
        let Ok(cmd) = std::fs::read(entry.path().join("cmdline")) else { continue };
        let args: Vec<String> = cmd.split(|b| *b == 0).map(|a| String::from_utf8_lossy(a).into_owned()).collect();
        if args.iter().any(|a| a == stage)
            && args.iter().any(|a| a.contains(&*config.parent().unwrap().to_string_lossy()))
        {
            out.push(pid);
        }
    }
    out
}

fn contiguous_from_zero(seqs: &[u64]) -> bool {
    seqs.iter().enumerate().all(|(i, s)| *s == i as u64)
}

#[test]
fn a_run_completes_records_everything_and_loses_no_control_sample() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    let config = write_config(dir.path(), "t_complete", 5.0);
    let code = wait(start(&config), Duration::from_secs(60));
    assert_eq!(code, 0);
    let out = dir.path().join("out");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("| slave |") && report.contains("Completed"), "{report}");
    let mcap = out.join("teleopd.mcap");
    // The summary section is there: the file was finished.
    let bytes = std::fs::read(&mcap).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("finalised MCAP has a summary");
    assert!(summary.chunk_indexes.len() > 1, "chunked");
    // The handshake loses nothing: the recorder has every glove sample and
    // every intent from the first on, and the slave saw intents.
    let glove = read_topic::<GloveSample>(&mcap, services::GLOVE).unwrap();
    let seqs: Vec<u64> = glove.iter().map(|(_, g)| g.header.seq).collect();
    assert!(seqs.len() > 300, "{} glove samples", seqs.len());
    assert!(contiguous_from_zero(&seqs), "glove samples lost: {:?}", &seqs[..10.min(seqs.len())]);
    let intents = read_topic::<Intent>(&mcap, services::INTENT_TX).unwrap();
    assert!(contiguous_from_zero(&intents.iter().map(|(_, i)| i.header.seq).collect::<Vec<_>>()));
    let states = read_topic::<HandState>(&mcap, services::HAND_STATE_TX).unwrap();
    assert!(states.iter().any(|(_, s)| s.intent_seq > 0), "the slave applied intents");
    // Every stage passed messages on: the link delivered intents to the slave
    // and hand states back to the master, with no sequence number seen twice.
    let rx = read_topic::<Intent>(&mcap, services::INTENT_RX).unwrap();
    assert!(rx.len() > intents.len() * 9 / 10, "{} of {} intents crossed the link", rx.len(), intents.len());
    let back = read_topic::<HandState>(&mcap, services::HAND_STATE_RX).unwrap();
    assert!(back.len() > states.len() * 9 / 10);
    // The hand followed the intent: over all three axes, the object's
    // rotation correlates with the applied goal angle (the estimator
    // spreads a z task over several axes, see docs/intent-accuracy.md).
    let goal: std::collections::HashMap<u64, [f64; 3]> =
        rx.iter().map(|(_, i)| (i.header.seq, i.theta_predicted)).collect();
    // Pair each hand state with the goal applied `lag` states earlier: the
    // hand needs time to move, more when the machine is loaded; take the
    // best lag up to 0.5 s (hand states come at 100 Hz).
    let corr_at = |lag: usize| -> f64 {
        let pairs: Vec<(f64, f64)> = states
            .iter()
            .zip(states.iter().skip(lag))
            .filter(|((_, s), _)| s.intent_seq > 0)
            .filter_map(|((_, then), (_, later))| {
                goal.get(&then.intent_seq).map(|g| (0..3).map(move |k| (g[k], later.object_rotation[k])))
            })
            .flatten()
            .collect();
        let n = pairs.len() as f64;
        let (mg, mo) = (pairs.iter().map(|p| p.0).sum::<f64>() / n, pairs.iter().map(|p| p.1).sum::<f64>() / n);
        let cov: f64 = pairs.iter().map(|(g, o)| (g - mg) * (o - mo)).sum();
        let vg: f64 = pairs.iter().map(|(g, _)| (g - mg).powi(2)).sum();
        let vo: f64 = pairs.iter().map(|(_, o)| (o - mo).powi(2)).sum();
        cov / (vg * vo).sqrt()
    };
    let (lag, corr) = (0..=50).map(|l| (l, corr_at(l))).fold((0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
    let spread = {
        let g: Vec<f64> = rx.iter().flat_map(|(_, i)| i.theta_predicted).collect();
        let m = g.iter().sum::<f64>() / g.len() as f64;
        (g.iter().map(|x| (x - m).powi(2)).sum::<f64>() / g.len() as f64).sqrt()
    };
    eprintln!("goal spread {spread:.3} rad, correlation {corr:.3} at a lag of {lag} hand states");
    assert!(spread > 0.02, "the operator moved: {spread}");
    assert!(corr > 0.6, "object rotation follows the goal: correlation {corr}");
}

#[test]
fn sigint_stops_every_stage_and_finalises_the_recording() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    let config = write_config(dir.path(), "t_sigint", 0.0);
    let child = start(&config);
    std::thread::sleep(Duration::from_secs(4));
    let pid = child.id() as i32;
    unsafe { libc::kill(pid, libc::SIGINT) };
    let code = wait(child, Duration::from_secs(30));
    assert_eq!(code, 130, "interrupted cleanly");
    for stage in ["master", "link", "slave", "record"] {
        assert!(pids_of(stage, &config).is_empty(), "{stage} still running");
    }
    let bytes = std::fs::read(dir.path().join("out/teleopd.mcap")).unwrap();
    assert!(mcap::Summary::read(&bytes).unwrap().is_some(), "MCAP finalised after SIGINT");
}

fn wait_for_stage(stage: &str, config: &Path, not: Option<i32>) -> i32 {
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        if let Some(p) = pids_of(stage, config).into_iter().find(|p| Some(*p) != not) {
            return p;
        }
        assert!(Instant::now() < deadline, "{stage} never (re)started");
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Messages readable from a recording that may have been cut short (its
/// recorder was killed): everything up to the damaged tail.
fn readable_messages(path: &Path) -> usize {
    let bytes = std::fs::read(path).unwrap();
    match mcap::MessageStream::new(&bytes) {
        Ok(stream) => stream.take_while(|m| m.is_ok()).count(),
        Err(_) => 0,
    }
}

#[test]
fn kill_9_of_each_stage_in_turn_is_survived() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    let config = write_config(dir.path(), "t_restart", 14.0);
    let child = start(&config);
    std::thread::sleep(Duration::from_secs(2));
    for stage in ["slave", "link", "master", "record"] {
        let victim = wait_for_stage(stage, &config, None);
        std::thread::sleep(Duration::from_millis(1500));
        unsafe { libc::kill(victim, libc::SIGKILL) };
        // Restarted (how fast: `cargo bench -p teleopd --bench restart`, BENCHMARKS.md).
        let new = wait_for_stage(stage, &config, Some(victim));
        assert_ne!(new, victim);
    }
    let code = wait(child, Duration::from_secs(60));
    assert_eq!(code, 0);
    let report = std::fs::read_to_string(dir.path().join("out/report.md")).unwrap();
    for stage in ["master", "link", "slave", "record"] {
        let row = report.lines().find(|l| l.starts_with(&format!("| {stage} |"))).unwrap();
        assert!(row.trim_end().ends_with("| 1 |"), "one restart: {row}");
    }
    // The killed recorder's part keeps what it had written and was repaired
    // into a finished file; the new one is finished; the run went on and
    // the hand still got intents.
    let recordings: Vec<PathBuf> =
        report.lines().filter_map(|l| l.strip_prefix("Recording: ")).map(PathBuf::from).collect();
    assert_eq!(recordings.len(), 2, "{report}");
    assert!(
        report.contains("2 part(s), 2 readable") && report.contains("| teleopd.mcap |") && report.contains("repaired"),
        "{report}"
    );
    assert!(readable_messages(&recordings[0]) > 100);
    for part in &recordings {
        let bytes = std::fs::read(part).unwrap();
        assert!(mcap::Summary::read(&bytes).unwrap().is_some(), "{} finished", part.display());
    }
    let states = read_topic::<HandState>(&recordings[1], services::HAND_STATE_TX).unwrap();
    assert!(states.iter().any(|(_, s)| s.intent_seq > 0));
    // The slave followed the restarted master at once, though its intents
    // are numbered from 0 again: the hand answers intents tens of ms old
    // (the 5g link), not the old master's last one.
    let fresh =
        states.iter().filter(|(_, s)| s.header.stamp_ns.saturating_sub(s.intent_stamp_ns) < 250_000_000).count();
    assert!(fresh * 10 > states.len() * 8, "{fresh} of {} hand states answer a fresh intent", states.len());
}

#[test]
fn stale_resources_of_a_crashed_run_are_recovered() {
    let _serial = serial();
    let dir = tempfile::tempdir().unwrap();
    let config = write_config(dir.path(), "t_stale", 0.0);
    let child = start(&config);
    for stage in ["master", "link", "slave", "record"] {
        wait_for_stage(stage, &config, None);
    }
    std::thread::sleep(Duration::from_secs(1));
    // Crash everything at once: no process gets to clean up.
    let mut all: Vec<i32> = ["master", "link", "slave", "record"].iter().flat_map(|s| pids_of(s, &config)).collect();
    all.push(child.id() as i32);
    for pid in all {
        unsafe { libc::kill(pid, libc::SIGKILL) };
    }
    let _ = wait(child, Duration::from_secs(10));
    std::thread::sleep(Duration::from_millis(200));
    // Nobody finished or repaired the recording: standard readers refuse
    // it; `teleopd recover` writes a finished copy of all it holds.
    let killed = dir.path().join("out/teleopd.mcap");
    assert!(mcap::Summary::read(&std::fs::read(&killed).unwrap()).map_or(true, |s| s.is_none()));
    let copy = dir.path().join("recovered.mcap");
    let out = Command::new(env!("CARGO_BIN_EXE_teleopd")).arg("recover").arg(&killed).arg(&copy).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let bytes = std::fs::read(&copy).unwrap();
    assert!(mcap::Summary::read(&bytes).unwrap().is_some());
    let all = mcap::MessageStream::new(&bytes).unwrap().collect::<Result<Vec<_>, _>>().unwrap();
    assert_eq!(all.len(), readable_messages(&killed), "every message before the damaged tail");
    assert!(all.len() > 100);
    // A new daemon on the same services starts, runs and finishes cleanly,
    // and first repairs the part the killed run left.
    let config2 = write_config(dir.path(), "t_stale", 4.0);
    let code = wait(start(&config2), Duration::from_secs(60));
    assert_eq!(code, 0);
    let report = std::fs::read_to_string(dir.path().join("out/report.md")).unwrap();
    let slave = report.lines().find(|l| l.starts_with("| slave |")).unwrap();
    assert!(!slave.contains("no statistics"), "{report}");
    let repaired = std::fs::read(&killed).unwrap();
    assert!(mcap::Summary::read(&repaired).unwrap().is_some(), "the left-over part was repaired");
    assert_eq!(mcap::MessageStream::new(&repaired).unwrap().count(), all.len());
}

#[test]
fn a_bad_configuration_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, DEFAULT_TOML.replace("[slave]", "[slave]\nturbo = true")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_teleopd")).arg("--config").arg(&path).arg("config").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml") && err.contains("turbo"), "{err}");
}

/// A resource a stage needs is missing or bad: `teleopd run` refuses to
/// start (exit 2) with one message naming the file and the key, and starts
/// no stage (no restart loop, no recording).
#[test]
fn a_start_up_error_is_one_message_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let damaged = dir.path().join("damaged.safetensors");
    let mut weights =
        std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/attention_cnn.safetensors")).unwrap();
    let n = weights.len();
    weights[n - 100] ^= 0x40; // inside the tensor data
    std::fs::write(&damaged, weights).unwrap();
    let cases: [(&str, String, &str); 4] = [
        ("slave.urdf", "/nonexistent/hand.urdf".into(), "no such file"),
        ("master.model", "/nonexistent/attention_cnn.safetensors".into(), "no such file"),
        ("master.model", damaged.display().to_string(), "checksum"),
        ("link.to_robot", "/nonexistent/profile.toml".into(), "No such file"),
    ];
    for (i, (key, value, why)) in cases.iter().enumerate() {
        let mut c = Config::default();
        c.run.out_dir = dir.path().join(format!("out{i}")).display().to_string();
        c.run.ipc_namespace = "t_startup".into();
        let mut table: toml::Table = toml::from_str(&toml::to_string(&c).unwrap()).unwrap();
        let (section, field) = key.split_once('.').unwrap();
        table[section].as_table_mut().unwrap().insert(field.into(), toml::Value::String(value.clone()));
        let path = dir.path().join(format!("c{i}.toml"));
        std::fs::write(&path, toml::to_string(&table).unwrap()).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_teleopd")).arg("--config").arg(&path).arg("run").output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{key}: {err}");
        let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{key}: one message: {err}");
        assert!(lines[0].contains(key) && lines[0].contains(value.as_str()) && lines[0].contains(why), "{err}");
        assert_eq!(lines[0].matches(why).count(), 1, "the cause said once: {err}");
        assert!(!dir.path().join(format!("out{i}/teleopd.mcap")).exists(), "no stage started");
    }
}
