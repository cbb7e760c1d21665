//! One estimator step (paper and SO(3) variants) beside one synthetic
//! glove sample, measured in the same run.

use criterion::{Criterion, criterion_group, criterion_main};
use telehand_intent::{EstimatorConfig, GLOVE_NEUTRAL, Integration, IntentEstimator};
use telehand_msgs::{GloveSample, Header};

fn bench(c: &mut Criterion) {
    for (name, integration) in [("estimator_step_paper", Integration::Paper), ("estimator_step_so3", Integration::So3)]
    {
        let mut est = IntentEstimator::dexmo_allegro(EstimatorConfig { integration, ..Default::default() }).unwrap();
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
