//! Cost per packet of push + pop, per profile, beside a plain `VecDeque`
//! push/pop baseline measured in the same run.
//!
//! ```text
//! cargo bench -p telehand-link-emulator --bench channel
//! ```

use std::collections::VecDeque;
use std::hint::black_box;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use telehand_link_emulator::{Channel, Nanos, Profile};

/// Packets per iteration: a steady stream at 1 kHz, popped as time goes,
/// after a warm-up that fills the in-flight queue to its steady size.
const BATCH: u64 = 1000;
const SPACING_NS: u64 = 1_000_000;
type Msg = [u8; 64];

fn bench_profile(c: &mut Criterion, name: &str) {
    let profile = Profile::builtin(name).unwrap();
    let mut ch: Channel<Msg> = Channel::new(&profile, 1).unwrap();
    let mut t = 0u64;
    // Warm-up: 10 s of traffic.
    for _ in 0..10_000 {
        t += SPACING_NS;
        ch.push([0u8; 64], Nanos(t));
        ch.pop_ready(Nanos(t), |d| {
            black_box(d);
        });
    }
    let mut g = c.benchmark_group("link_emulator");
    g.throughput(Throughput::Elements(BATCH));
    g.bench_function(format!("push_pop/{name}"), |b| {
        b.iter(|| {
            for _ in 0..BATCH {
                t += SPACING_NS;
                black_box(ch.push(black_box([0u8; 64]), Nanos(t)));
                ch.pop_ready(Nanos(t), |d| {
                    black_box(d);
                });
            }
        })
    });
    g.finish();
}

fn bench_baseline(c: &mut Criterion) {
    let mut g = c.benchmark_group("link_emulator");
    g.throughput(Throughput::Elements(BATCH));
    g.bench_function("push_pop/vecdeque_baseline", |b| {
        b.iter_batched_ref(
            || {
                let mut q: VecDeque<(u64, Msg)> = VecDeque::with_capacity(4096);
                for i in 0..20 {
                    q.push_back((i, [0u8; 64]));
                }
                q
            },
            |q| {
                for i in 0..BATCH {
                    q.push_back(black_box((i, [0u8; 64])));
                    black_box(q.pop_front());
                }
            },
            BatchSize::SmallInput,
        )
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench_baseline(c);
    for name in ["ideal", "lan", "5g", "wan-lossy", "satellite"] {
        bench_profile(c, name);
    }
}

criterion_group!(channel, benches);
criterion_main!(channel);
