//! One estimator step (paper and SO(3) variants, and the daemon's default:
//! the glove grasp, bare and behind the encoders' jitter filter) beside
//! one synthetic glove sample, measured in the same run.

use criterion::{Criterion, criterion_group, criterion_main};
use telehand_intent::{ContactModel, EstimatorConfig, GLOVE_NEUTRAL, Integration, IntentEstimator, JitterConfig};
use telehand_msgs::{GloveSample, Header};

fn bench(c: &mut Criterion) {
    let paper = EstimatorConfig::default();
    let variants = [
        ("estimator_step_paper", EstimatorConfig { integration: Integration::Paper, ..paper.clone() }),
        ("estimator_step_so3", EstimatorConfig { integration: Integration::So3, ..paper.clone() }),
        ("estimator_step_glove", EstimatorConfig { contacts: ContactModel::Glove, ..paper.clone() }),
        (
            "estimator_step_glove_filtered",
            EstimatorConfig { contacts: ContactModel::Glove, jitter: JitterConfig::TELEOPD, ..paper.clone() },
        ),
    ];
    for (name, config) in variants {
        let mut est = IntentEstimator::dexmo_allegro(config).unwrap();
        let mut s = GloveSample { encoders: GLOVE_NEUTRAL, ..Default::default() };
        let mut k = 0u64;
        c.bench_function(name, |b| {
            b.iter(|| {
                k += 1;
                s.header = Header { seq: k, stamp_ns: k * 10_000_000 };
                s.encoders[1] = 0.7 + 0.1 * ((k % 628) as f64 * 0.01);
                std::hint::black_box(est.step(std::hint::black_box(&s)).unwrap().theta)
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
