//! `teleopd sim` (one thread, simulated clock) and `teleopd run` (the
//! real processes over iceoryx2, monotonic clock) run the same stages
//! through the same runner: with the same seed, an ideal link and a fixed
//! lookahead they read the same glove samples and send the same intent
//! for every one, bit for bit (the stamps on the same grid, shifted by
//! when each run began), and the slave sends the same commands, at the
//! impedance rate, for an impedance rate that is not a whole fraction of
//! the plant's.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use telehand_msgs::{GloveSample, HandCommand, Intent, Wire, services};
use teleopd::config::Config;
use teleopd::recorder::read_topic;

const SECONDS: f64 = 4.0;
const PLANT_HZ: f64 = 1000.0;
/// 2.5 plant ticks per command: not the 3 `teleopd sim` once hard-coded,
/// and not a whole number (rounding it gave 333 Hz).
const IMPEDANCE_HZ: f64 = 400.0;

fn config(dir: &Path) -> std::path::PathBuf {
    let mut c = Config::default();
    c.run.duration_s = SECONDS;
    c.run.seed = 17;
    c.run.ipc_namespace = "t_sim_and_run".into();
    c.run.out_dir = dir.join("run").display().to_string();
    c.link.to_robot = "ideal".into();
    c.link.to_operator = "ideal".into();
    c.master.lookahead = teleopd::config::Lookahead::Fixed(5);
    c.slave.plant_hz = PLANT_HZ;
    c.slave.impedance_hz = IMPEDANCE_HZ;
    let path = dir.join("teleopd.toml");
    std::fs::write(&path, toml::to_string(&c).unwrap()).unwrap();
    path
}

/// Runs `teleopd --config CONFIG ARGS...` with a watchdog.
fn teleopd(config: &Path, args: &[&str]) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_teleopd"))
        .arg("--config")
        .arg(config)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("teleopd {args:?} did not finish within 120 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "teleopd {args:?}: {status}");
}

/// The bytes of `msg` with its stamp moved back by `offset` ns.
fn shifted<T: Wire + Copy>(mut msg: T, offset: u64, header: fn(&mut T) -> &mut telehand_msgs::Header) -> Vec<u8> {
    header(&mut msg).stamp_ns -= offset;
    msg.to_bytes().to_vec()
}

#[test]
fn sim_and_run_send_the_same_intent_for_every_glove_sample_and_the_same_commands() {
    let dir = tempfile::tempdir().unwrap();
    let config = config(dir.path());
    let sim = dir.path().join("sim.mcap");
    teleopd(&config, &["sim", "--record", sim.to_str().unwrap()]);
    teleopd(&config, &["run"]);
    let run = dir.path().join("run").join("teleopd.mcap");

    let (sim_glove, run_glove) = (
        read_topic::<GloveSample>(&sim, services::GLOVE).unwrap(),
        read_topic::<GloveSample>(&run, services::GLOVE).unwrap(),
    );
    assert!(run_glove.len() as f64 > 0.75 * SECONDS * 100.0, "{} glove samples in the run", run_glove.len());
    let offset = run_glove[0].1.header.stamp_ns - sim_glove[0].1.header.stamp_ns;
    let n = run_glove.len().min(sim_glove.len());
    for ((_, s), (_, r)) in sim_glove.iter().zip(&run_glove).take(n) {
        assert_eq!(
            shifted(*s, 0, |m| &mut m.header),
            shifted(*r, offset, |m| &mut m.header),
            "glove sample {} differs (run stamp {} ns, sim {} ns + {offset})",
            r.header.seq,
            r.header.stamp_ns,
            s.header.stamp_ns
        );
    }

    let (sim_intents, run_intents) = (
        read_topic::<Intent>(&sim, services::INTENT_TX).unwrap(),
        read_topic::<Intent>(&run, services::INTENT_TX).unwrap(),
    );
    assert!(run_intents.len() + 5 >= n, "{} intents for {n} glove samples", run_intents.len());
    let (mut compared, mut predicted) = (0, 0);
    for ((_, s), (_, r)) in sim_intents.iter().zip(&run_intents).take(n) {
        assert_eq!(s.glove_seq, r.glove_seq);
        // (none until the predictor's window is full)
        assert!([0, 5].contains(&r.lookahead_steps), "the fixed lookahead: {}", r.lookahead_steps);
        predicted += (r.is_predicted == 1) as usize;
        assert_eq!(
            shifted(*s, 0, |m| &mut m.header),
            shifted(*r, offset, |m| &mut m.header),
            "the intent for glove sample {} differs",
            r.glove_seq
        );
        compared += 1;
    }
    assert!(compared > 300 && predicted > 250, "{compared} intents compared, {predicted} predicted");
    let moved =
        run_intents.iter().map(|(_, i)| i.theta.iter().map(|x| x.abs()).fold(0.0, f64::max)).fold(0.0, f64::max);
    assert!(moved > 0.02, "the operator moved: {moved} rad");

    // Commands: the same ones in both, IMPEDANCE_HZ of every PLANT_HZ
    // plant ticks, 2 or 3 ticks apart.
    let seqs = |p: &Path| -> Vec<u64> {
        read_topic::<HandCommand>(p, services::HAND_COMMAND).unwrap().iter().map(|(_, c)| c.header.seq).collect()
    };
    let (sim_cmd, run_cmd) = (seqs(&sim), seqs(&run));
    let last = *run_cmd.last().unwrap();
    assert!(last > PLANT_HZ as u64, "{last} plant ticks in the run");
    let sim_cmd: Vec<u64> = sim_cmd.into_iter().filter(|&s| s <= last).collect();
    assert_eq!(sim_cmd, run_cmd, "sim and run send commands on different plant ticks");
    let first_second = run_cmd.iter().filter(|&&s| s < PLANT_HZ as u64).count();
    assert_eq!(first_second as f64, IMPEDANCE_HZ, "commands in the first {PLANT_HZ} plant ticks");
    assert!(run_cmd.windows(2).all(|w| [2, 3].contains(&(w[1] - w[0]))), "commands 2 or 3 ticks apart");
}
