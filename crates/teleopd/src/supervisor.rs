//! `teleopd run`: starts the stage processes from one configuration,
//! watches their heartbeats, restarts a stage that dies or stalls, shows
//! live figures, and on SIGINT/SIGTERM (or at the end of the run) stops
//! them all, lets the recorder finalise its file, and writes the report.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use telehand_msgs::{Heartbeat, StageId, StageStats, services};

use crate::clock::now_ns;
use crate::config::{Config, Stage};
use crate::recovery::{PartReport, repair_in_place};
use crate::transport::Transport;

/// Exit status of `teleopd run`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The configured duration ran out; every stage stopped cleanly.
    Completed = 0,
    /// A stage could not be kept running (restarted too often) or failed to stop.
    StageFailed = 1,
    /// Stopped by SIGINT or SIGTERM; every stage stopped cleanly.
    Interrupted = 130,
}

struct Running {
    stage: Stage,
    child: Child,
    started: Instant,
    restarts: u32,
    /// The recorder's file.
    output: Option<PathBuf>,
}

/// A recording part and how it ended.
struct Part {
    path: PathBuf,
    /// When its recorder was found dead (monotonic ns), if it was, and the
    /// repair of what it left, under way.
    killed: Option<(u64, std::thread::JoinHandle<Result<PartReport>>)>,
}

/// Most restarts of one stage before the run gives up.
pub const MAX_RESTARTS: u32 = 5;

fn spawn(
    stage: Stage,
    config: &Config,
    config_path: &Path,
    recordings: &mut Vec<Part>,
) -> Result<(Child, Option<PathBuf>)> {
    let mut cmd = if stage == Stage::Plant {
        // An external program (the MuJoCo plant by default), not a teleopd subcommand.
        let (program, args) = config.plant.command.split_first().context("plant.command is empty")?;
        let mut cmd = Command::new(program);
        cmd.args(args).arg("--config").arg(config_path);
        cmd
    } else {
        let exe = std::env::current_exe().context("locating the teleopd executable")?;
        let mut cmd = Command::new(exe);
        cmd.arg("--config").arg(config_path).arg(stage.name());
        cmd
    };
    if stage == Stage::Record {
        // Never overwrite: a restarted recorder (or a new run in the same
        // folder) writes the next free name.
        let dir = config_path.parent().unwrap_or(Path::new("."));
        let mut path = crate::stages::unused_path(&dir.join("teleopd.mcap"));
        while recordings.iter().any(|p| p.path == path) {
            path = crate::stages::unused_path(&path.with_extension("next.mcap"));
        }
        cmd.arg("--output").arg(&path);
        recordings.push(Part { path: path.clone(), killed: None });
    }
    let output = (stage == Stage::Record).then(|| recordings.last().expect("pushed").path.clone());
    let child =
        cmd.stdin(Stdio::null()).stdout(Stdio::null()).stderr(Stdio::inherit()).spawn().with_context(
            || match stage {
                Stage::Plant => format!("starting the plant stage ({:?})", config.plant.command),
                _ => format!("starting the {} stage", stage.name()),
            },
        )?;
    Ok((child, output))
}

/// Repairs, in the background, the part a dead recorder left.
fn repair_part(recordings: &mut [Part], path: &Path) {
    if let Some(part) = recordings.iter_mut().find(|p| p.path == path) {
        let p = part.path.clone();
        part.killed = Some((now_ns(), std::thread::spawn(move || repair_in_place(&p))));
    }
}

/// Repairs the unfinished recordings a killed run left in `dir`
/// (`teleopd*.mcap`), so they open in standard readers.
fn repair_leftovers(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for path in entries.flatten().map(|e| e.path()) {
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if !(name.starts_with("teleopd") && name.ends_with(".mcap")) {
            continue;
        }
        // A finished file is only looked at (its footer and summary).
        match repair_in_place(&path) {
            Ok(r) if r.intact => {}
            Ok(r) => tracing::warn!(
                "{}: left unfinished by an earlier run; repaired ({} messages in {} chunks kept)",
                path.display(),
                r.messages,
                r.chunks
            ),
            Err(e) => tracing::error!("{}: left unfinished by an earlier run; cannot repair: {e:#}", path.display()),
        }
    }
}

fn signal(child: &Child, sig: i32) {
    // SAFETY: kill(2) on a pid we spawned and have not reaped.
    unsafe {
        libc::kill(child.id() as i32, sig);
    }
}

/// Runs the supervisor; returns how the run ended and the report's path.
pub fn run(config: &Config, stop: Arc<AtomicBool>) -> Result<(Outcome, PathBuf)> {
    let out = PathBuf::from(&config.run.out_dir);
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;

    // Everything the stages will open, checked once before any starts: a
    // start-up error is one message and exit 2, not a restart loop.
    crate::preflight::check(config, &out).context("start-up check")?;

    let config_path = out.join("config.toml");
    std::fs::write(&config_path, toml::to_string(config)?)
        .with_context(|| format!("writing {}", config_path.display()))?;

    let t = Transport::new("supervisor", &config.run.ipc_namespace)?;
    let heartbeats = t.subscriber::<Heartbeat>(services::HEARTBEAT)?;
    let stats = t.subscriber::<StageStats>(services::STAGE_STATS)?;

    // The recorder first, so it is subscribed before anything is published.
    let mut order = config.run.stages.clone();
    if config.bridge.enabled && !order.contains(&Stage::Bridge) {
        order.push(Stage::Bridge);
    }
    order.sort_by_key(|s| if *s == Stage::Record { 0 } else { 1 });
    repair_leftovers(&out);
    let mut running = Vec::new();
    let mut recordings = Vec::new();
    let start_ns = now_ns();
    for stage in order {
        let (child, output) = spawn(stage, config, &config_path, &mut recordings)?;
        running.push(Running { stage, child, started: Instant::now(), restarts: 0, output });
    }

    let start = Instant::now();
    let timeout = Duration::from_millis(config.run.heartbeat_timeout_ms);
    let grace = Duration::from_millis(config.run.handshake_timeout_ms) + timeout;
    let mut last_beat: HashMap<u32, Instant> = HashMap::new();
    let mut latest: HashMap<u32, StageStats> = HashMap::new();
    let mut last_print = Instant::now();
    let mut outcome = Outcome::Completed;
    let duration = (config.run.duration_s > 0.0).then(|| Duration::from_secs_f64(config.run.duration_s));
    loop {
        std::thread::sleep(Duration::from_millis(50));
        if stop.load(Ordering::Relaxed) {
            outcome = Outcome::Interrupted;
            break;
        }
        if duration.is_some_and(|d| start.elapsed() >= d) {
            break;
        }
        heartbeats.drain(|h| {
            last_beat.insert(h.stage, Instant::now());
        })?;
        stats.drain(|s| {
            latest.insert(s.stage, s);
        })?;
        for r in running.iter_mut() {
            let id = r.stage.id() as u32;
            let exited = r.child.try_wait()?.map(|s| s.to_string());
            let stalled = r.started.elapsed() > grace
                && last_beat.get(&id).is_none_or(|t| t.elapsed() > timeout && t.elapsed() < r.started.elapsed());
            if exited.is_none() && !stalled {
                continue;
            }
            let why = exited.unwrap_or_else(|| "heartbeat lost".into());
            if r.restarts >= MAX_RESTARTS {
                tracing::error!("stage {} failed ({why}) {} times; giving up", r.stage.name(), r.restarts + 1);
                outcome = Outcome::StageFailed;
                continue;
            }
            tracing::warn!("stage {} died ({why}); restarting", r.stage.name());
            if r.child.try_wait()?.is_none() {
                let _ = r.child.kill();
                let _ = r.child.wait();
            }
            if let Some(dead) = r.output.take() {
                // The new recorder writes a new part at once; the old one
                // is repaired beside it.
                repair_part(&mut recordings, &dead);
            }
            (r.child, r.output) = spawn(r.stage, config, &config_path, &mut recordings)?;
            r.started = Instant::now();
            r.restarts += 1;
            last_beat.remove(&id);
        }
        if outcome == Outcome::StageFailed {
            break;
        }
        if last_print.elapsed() >= Duration::from_secs(1) {
            last_print = Instant::now();
            eprintln!("{}", live_line(start.elapsed().as_secs_f64(), &latest, config));
        }
    }

    // Stop every stage; the recorder last, so it sees the final samples.
    let (recorders, others): (Vec<_>, Vec<_>) = running.iter_mut().partition(|r| r.stage == Stage::Record);
    let mut clean = true;
    for group in [others, recorders] {
        for r in &group {
            signal(&r.child, libc::SIGTERM);
        }
        for r in group {
            let deadline = Instant::now() + Duration::from_secs(5);
            loop {
                if let Some(status) = r.child.try_wait()? {
                    clean &= status.success();
                    if !status.success() {
                        tracing::warn!("stage {} exited with {status}", r.stage.name());
                    }
                    break;
                }
                if Instant::now() > deadline {
                    tracing::error!("stage {} did not stop; killing it", r.stage.name());
                    let _ = r.child.kill();
                    let _ = r.child.wait();
                    clean = false;
                    if let Some(dead) = r.output.take() {
                        repair_part(&mut recordings, &dead);
                    }
                    break;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
        }
    }
    stats.drain(|s| {
        latest.insert(s.stage, s);
    })?;
    if !clean && outcome == Outcome::Completed {
        outcome = Outcome::StageFailed;
    }
    let restarts: Vec<(Stage, u32)> = running.iter().map(|r| (r.stage, r.restarts)).collect();
    let mut report = report(config, start.elapsed().as_secs_f64(), &latest, &restarts, outcome);
    let parts: Vec<PathBuf> = recordings.iter().map(|p| p.path.clone()).collect();
    let _ = write!(report, "{}", recording_section(recordings, start_ns));
    let report_path = out.join("report.md");
    std::fs::write(&report_path, &report).with_context(|| format!("writing {}", report_path.display()))?;
    let mut stdout = std::io::stdout();
    let _ = stdout.write_all(report.as_bytes());
    let _ = stdout.write_all(where_things_are(&parts, &report_path, &out.join("config.toml")).as_bytes());
    Ok((outcome, report_path))
}

/// The closing lines of a run: where its files are and how to open them.
fn where_things_are(parts: &[PathBuf], report: &Path, config: &Path) -> String {
    // The layout beside the recording (an installed teleopd has no
    // config/ folder to point at).
    let layout = config.with_file_name("foxglove-layout.json");
    let written = crate::config::Resource::open(crate::config::FOXGLOVE_LAYOUT_NAME).and_then(|l| {
        std::fs::write(&layout, l.bytes()).with_context(|| format!("{}: cannot write", layout.display()))
    });
    if let Err(e) = written {
        tracing::warn!("foxglove layout: {e:#}");
    }
    let mut s = String::from("\nFiles:\n");
    for p in parts {
        let _ = writeln!(s, "  recording  {}", p.display());
    }
    let _ = writeln!(s, "  report     {}", report.display());
    let _ = writeln!(s, "  config     {}", config.display());
    let _ = writeln!(
        s,
        "Open the recording in Foxglove (Open local file) and import the layout {} (3D hand, goal vs object, \
         link delay, feedback).",
        layout.display()
    );
    if let Some(first) = parts.first() {
        let _ = writeln!(
            s,
            "Render it as a video: python -m telehand.view {} --out {} (scripts/run.sh --video does it after the run).",
            first.display(),
            first.with_extension("gif").display()
        );
    }
    s
}

fn live_line(t: f64, latest: &HashMap<u32, StageStats>, config: &Config) -> String {
    let mut s = format!("[{t:6.1} s]");
    let get = |id: StageId| latest.get(&(id as u32));
    if let Some(m) = get(StageId::Master) {
        let _ = write!(
            s,
            " master {} it, m={} pred {:.4} track {:.4} rad, rtt p50 {:.0} ms |",
            m.iterations, m.lookahead, m.error_rms_rad, m.tracking_rms_rad, m.latency_p50_ms
        );
        if let Some(g) = glove_drops(m, config) {
            let _ = write!(s, " {g} |");
        }
        if m.feedback_rendered > 0 {
            let _ = write!(
                s,
                " feedback peak {:.2}, {} of {} zeroed |",
                m.feedback_peak, m.feedback_zeroed, m.feedback_rendered
            );
        }
    }
    if let Some(l) = get(StageId::Link) {
        let _ = write!(s, " link delay p50 {:.1} p99 {:.1} ms |", l.latency_p50_ms, l.latency_p99_ms);
    }
    if let Some(v) = get(StageId::Slave) {
        let _ = write!(
            s,
            " slave lat p50 {:.1} p99 {:.1} ms, goal err {:.4} rad, response lag {:.0} ms, goal +{:.0} ms, misses {} |",
            v.latency_p50_ms,
            v.latency_p99_ms,
            v.error_rms_rad,
            v.response_lag_ms,
            v.goal_lookahead_ms,
            v.deadline_misses
        );
        if let Some(why) = start_blocked(v, config) {
            let _ = write!(s, " WAITING: {why} |");
        }
    }
    s
}

/// The master's glove input counts, where it has an input from outside
/// (the UDP glove): `malformed / stale / out of order`.
fn glove_drops(m: &StageStats, config: &Config) -> Option<String> {
    (config.master.glove_source == crate::config::GloveSourceKind::Udp).then(|| {
        format!(
            "glove dropped {} malformed / {} stale / {} out of order",
            m.input_malformed, m.input_stale, m.input_out_of_order
        )
    })
}

/// Why the slave is not commanding the hand (safe start), if it is not.
fn start_blocked(v: &StageStats, config: &Config) -> Option<String> {
    let j = v.start_blocked_joint.checked_sub(1)? as usize;
    let name = crate::config::hand_urdf_joint_names()
        .ok()
        .and_then(|n| n.get(j).cloned())
        .unwrap_or_else(|| format!("joint {j}"));
    Some(format!(
        "the hand's {name} is {:.3} rad from the controller's start pose (slave.start_max_error_rad = {})",
        v.start_blocked_rad, config.slave.start_max_error_rad
    ))
}

fn report(
    config: &Config,
    seconds: f64,
    latest: &HashMap<u32, StageStats>,
    restarts: &[(Stage, u32)],
    outcome: Outcome,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# teleopd run report\n");
    let _ = writeln!(
        s,
        "{seconds:.1} s; outcome {outcome:?}; link {} / {}; predictor {}; operator {} ({})\n",
        config.link.to_robot,
        config.link.to_operator,
        config.master.predictor,
        config.master.operator,
        config.master.motion.name()
    );
    let _ = writeln!(
        s,
        "| stage | iterations | deadline misses | rejected | mean step | max step | latency p50 / p99 | error RMS | restarts |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for (stage, n) in restarts {
        let Some(x) = latest.get(&(stage.id() as u32)) else {
            let _ = writeln!(s, "| {} | no statistics | | | | | | | {n} |", stage.name());
            continue;
        };
        let err = match stage {
            Stage::Master => {
                format!("pred {:.4}, track {:.4} rad (m = {})", x.error_rms_rad, x.tracking_rms_rad, x.lookahead)
            }
            Stage::Slave => format!(
                "goal {:.4} rad; response lag {:.0} ms, goal taken {:.0} ms ahead",
                x.error_rms_rad, x.response_lag_ms, x.goal_lookahead_ms
            ),
            _ => String::new(),
        };
        let lat = if *stage == Stage::Record {
            String::new()
        } else {
            crate::report::p50_p99(x.latency_p50_ms, x.latency_p99_ms)
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.1} µs | {:.1} µs | {lat} | {err} | {n} |",
            stage.name(),
            x.iterations,
            x.deadline_misses,
            x.rejected,
            x.mean_step_ns * 1e-3,
            x.max_step_ns * 1e-3
        );
    }
    let _ = writeln!(
        s,
        "\nLatency: master = glove sample to hand state back (round trip); link = one-way intent delay; slave = glove sample to intent applied."
    );
    if let Some(m) = latest.get(&(StageId::Master as u32)).filter(|m| m.feedback_rendered > 0) {
        let _ = writeln!(
            s,
            "\nHaptic feedback: {} rendered at {} Hz, {} zeroed (no hand state within {} ms), peak {:.3}{}.",
            m.feedback_rendered,
            config.master.feedback_rate_hz,
            m.feedback_zeroed,
            config.master.feedback_hold_ms,
            m.feedback_peak,
            if config.master.feedback_udp.is_empty() {
                String::new()
            } else {
                format!("; datagrams to {}", config.master.feedback_udp)
            }
        );
    }
    if let Some(g) = latest.get(&(StageId::Master as u32)).and_then(|m| glove_drops(m, config)) {
        let _ = writeln!(s, "\nUDP glove ({}): {g}.", config.master.udp_bind);
    }
    if let Some(why) = latest.get(&(StageId::Slave as u32)).and_then(|v| start_blocked(v, config)) {
        let _ = writeln!(s, "\nSafe start: the slave did not command the hand at the end: {why}.");
    }
    s
}

/// The report's account of the recording: its parts (one per recorder
/// process), what each holds, and what a killed recorder lost. Ends with
/// the `Recording: <path>` lines.
fn recording_section(recordings: Vec<Part>, start_ns: u64) -> String {
    let secs = |ns: u64| ns.saturating_sub(start_ns) as f64 * 1e-9;
    let mut rows = String::new();
    let mut paths = String::new();
    let (mut readable, n) = (0, recordings.len());
    for part in recordings {
        let (killed_ns, result) = match part.killed {
            Some((at, handle)) => {
                (Some(at), handle.join().unwrap_or_else(|_| Err(anyhow::anyhow!("the repair panicked"))))
            }
            // Stopped cleanly; a recorder that failed to finish is repaired here.
            None => (None, repair_in_place(&part.path)),
        };
        let _ = writeln!(paths, "Recording: {}", part.path.display());
        let name = part.path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
        match result {
            Ok(r) => {
                readable += 1;
                let span = r.log_time_ns.map_or("–".into(), |(a, b)| format!("{:.1}–{:.1} s", secs(a), secs(b)));
                let (state, lost) = match (r.intact, killed_ns) {
                    (true, None) => ("finished".to_string(), "nothing".to_string()),
                    (true, Some(_)) => ("finished before the recorder died".into(), "nothing".into()),
                    (false, at) => {
                        let after = r.log_time_ns.map_or(start_ns, |(_, b)| b);
                        let lost = match at {
                            Some(at) => format!(
                                "the chunk in flight: at most {:.2} s (last message kept at {:.2} s, recorder found dead at {:.2} s; {})",
                                at.saturating_sub(after) as f64 * 1e-9,
                                secs(after),
                                secs(at),
                                r.stopped_by.as_deref().unwrap_or("no summary")
                            ),
                            None => format!(
                                "the chunk in flight after {:.2} s ({})",
                                secs(after),
                                r.stopped_by.as_deref().unwrap_or("no summary")
                            ),
                        };
                        ("repaired".to_string(), lost)
                    }
                };
                let _ = writeln!(rows, "| {name} | {} | {} | {span} | {state} | {lost} |", r.messages, r.chunks);
            }
            Err(e) => {
                let _ = writeln!(rows, "| {name} | | | | unreadable: {e:#} | |");
            }
        }
    }
    let mut s = format!("\n## Recording\n\n{n} part(s), {readable} readable by standard MCAP readers.\n\n");
    let _ = writeln!(s, "| part | messages | chunks | log time | state | lost |\n|---|---|---|---|---|---|");
    s + &rows + "\n" + &paths
}
