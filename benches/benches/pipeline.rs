//! One in-process pipeline step, glove sample to joint command: the
//! master's tick (synthetic glove sample, intent estimation, prediction on
//! three axes) and the slave applying the intent and running its 1 kHz tick
//! (controller and 1 ms of the Rust plant). No link, no processes. The
//! 20 Hz resolved-rate step (with its grasp-force SOCP) runs every 50th
//! tick, so the mean includes it amortised; the breakdown is separate.
//! Once with the default predictor (attention-CNN, one per axis), once
//! with constant velocity.
//!
//! `sample_to_command` is the step with both ends exact: the glove sample
//! already made (a recorded synthetic stream, so the operator's IK is not
//! in it) and the joint command as it leaves the controller (the slave in
//! external-plant mode, fed a measured state, so no plant integration is
//! in it): estimation, three predictions, the goal, the controller's tick.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use telehand_glove::GloveSource;
use telehand_msgs::{GloveSample, HandState, PoseMsg};
use teleopd::config::Config;
use teleopd::pipeline::{GloveInput, MasterStage, SlaveStage, object_model};

/// A recorded glove stream replayed in a loop, its stamps and sequence
/// numbers continuing across the wrap.
struct Replay {
    samples: Vec<GloveSample>,
    next: usize,
    laps: u64,
    period_ns: u64,
}

impl GloveSource for Replay {
    fn next_sample(&mut self) -> telehand_glove::Result<Option<GloveSample>> {
        if self.next == self.samples.len() {
            self.next = 0;
            self.laps += 1;
        }
        let n = self.samples.len() as u64;
        let mut s = self.samples[self.next];
        s.header.seq += self.laps * n;
        s.header.stamp_ns += self.laps * n * self.period_ns;
        self.next += 1;
        Ok(Some(s))
    }
}

fn bench(c: &mut Criterion) {
    run(c, "attention-cnn");
    run(c, "constant-velocity");
}

fn run(c: &mut Criterion, predictor: &str) {
    // The default configuration (attention-CNN predictor), with the
    // lookahead fixed at the 5g figure: "auto" would predict nothing until
    // hand states come back, and none do in this bench.
    let mut config = Config::default();
    config.master.lookahead = teleopd::config::Lookahead::Fixed(8);
    config.master.predictor = predictor.parse().unwrap();
    let mut master = MasterStage::new(&config.master, config.run.seed, GloveInput::Synthetic).unwrap();
    let mut slave = SlaveStage::new(&config.slave).unwrap();
    let mut now: u64 = 1_000_000_000;
    // Warm up past the predictor's window.
    for _ in 0..100 {
        now += 10_000_000;
        if let Some((_, Some(i))) = master.tick(now).unwrap() {
            slave.on_intent(&i, now);
        }
        slave.tick(now).unwrap();
    }
    let mut g = c.benchmark_group(format!("pipeline/{predictor}"));
    g.bench_function("master_tick", |b| {
        b.iter(|| {
            now += 10_000_000;
            black_box(master.tick(now).unwrap())
        })
    });
    g.bench_function("glove_to_command", |b| {
        b.iter(|| {
            now += 1_000_000;
            if let Some((_, Some(i))) = master.tick(now).unwrap() {
                slave.on_intent(&i, now);
            }
            black_box(slave.tick(now).unwrap())
        })
    });
    g.bench_function("slave_tick", |b| {
        b.iter(|| {
            now += 1_000_000;
            black_box(slave.tick(now).unwrap())
        })
    });

    // Glove sample (recorded) to joint command (no plant).
    let mut recorder = MasterStage::new(&config.master, config.run.seed, GloveInput::Synthetic).unwrap();
    let mut t = 1_000_000_000u64;
    let period = (1e9 / config.master.glove_rate_hz) as u64;
    let samples: Vec<GloveSample> = (0..20_000)
        .map(|_| {
            t += period;
            recorder.tick(t).unwrap().unwrap().0
        })
        .collect();
    let start = samples[0].header.stamp_ns;
    let replay = Replay { samples, next: 0, laps: 0, period_ns: period };
    let mut master = MasterStage::new(&config.master, config.run.seed, GloveInput::Live(Box::new(replay))).unwrap();
    let mut ext = config.clone();
    ext.slave.plant = teleopd::config::PlantKind::External;
    let mut slave = SlaveStage::new(&ext.slave).unwrap();
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../urdf/allegro_hand_right.urdf");
    let model = telehand_kinematics::Model::from_urdf_file(urdf).unwrap();
    let grasp =
        telehand_controller::Grasp::tripod(&model, object_model(ext.slave.shape, ext.slave.size_m, 0.0)).unwrap();
    let mut measured = HandState::default();
    measured.q.copy_from_slice(&grasp.q_ref);
    let r = nalgebra::UnitQuaternion::from_matrix(&grasp.reference_pose.rotation);
    measured.object = PoseMsg { position: grasp.reference_pose.translation.into(), orientation: [r.i, r.j, r.k, r.w] };
    let mut now = start;
    let mut step = |now: u64, seq: u64| {
        measured.header.seq = seq;
        slave.on_plant_state(&measured, now);
        if let Some((_, Some(i))) = master.tick(now).unwrap() {
            slave.on_intent(&i, now);
        }
        slave.tick(now).unwrap().0
    };
    for k in 0..100 {
        now += period;
        step(now, k);
    }
    let mut seq = 100;
    g.bench_function("sample_to_command", |b| {
        b.iter(|| {
            now += period;
            seq += 1;
            black_box(step(now, seq))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
