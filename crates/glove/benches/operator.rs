//! One synthetic-operator sample (IK fit, noise, quantisation).

use criterion::{Criterion, criterion_group, criterion_main};
use telehand_glove::prelude::*;

fn bench(c: &mut Criterion) {
    let task = TaskSpec::new(Axis::Y).with_duration(1e6);
    let mut op =
        Operator::new(OperatorProfile::by_name("steady").unwrap(), ObjectSpec::new(Shape::Sphere, 0.06), task, 1)
            .unwrap();
    c.bench_function("operator_sample", |b| b.iter(|| std::hint::black_box(op.next_sample().unwrap())));
}

criterion_group!(benches, bench);
criterion_main!(benches);
