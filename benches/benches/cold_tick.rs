//! The master's tick as the daemon runs it, at 100 Hz with the thread
//! asleep in between, beside the same tick back to back (warm) and back to
//! back after sweeping 8 MiB of memory (caches evicted, CPU busy): which of
//! sleeping and eviction makes the daemon's tick slower than criterion's.
//!
//! `cargo bench -p telehand-benches --bench cold_tick`

use std::hint::black_box;
use std::time::Duration;

use teleopd::clock::{Window, now_ns};
use teleopd::config::Config;
use teleopd::pipeline::{GloveInput, MasterStage};

const N: usize = 500;

fn main() {
    teleopd::clock::precise_timers();
    let mut config = Config::default();
    config.master.lookahead = teleopd::config::Lookahead::Fixed(8);
    let mut master = MasterStage::new(&config.master, config.run.seed, GloveInput::Synthetic).unwrap();
    let mut t = 1_000_000_000u64;
    for _ in 0..100 {
        t += 10_000_000;
        master.tick(t).unwrap();
    }
    let mut sweep = vec![0u8; 8 << 20];
    let mut run = |name: &str, before: &mut dyn FnMut()| {
        let mut w = Window::new(N);
        for _ in 0..N {
            before();
            t += 10_000_000;
            let a = now_ns();
            black_box(master.tick(t).unwrap());
            w.push((now_ns() - a) as f64);
        }
        println!("{name:<34} p50 {:>7.1} µs   p99 {:>7.1} µs", w.percentile(50.0) * 1e-3, w.percentile(99.0) * 1e-3);
        w.percentile(50.0)
    };
    let warm = run("back to back (warm)", &mut || {});
    let slept = run("asleep 10 ms before each", &mut || std::thread::sleep(Duration::from_millis(10)));
    let swept = run("8 MiB swept before each", &mut || {
        for b in sweep.iter_mut().step_by(64) {
            *b = b.wrapping_add(1);
        }
        black_box(&sweep);
    });
    let spun = run("asleep 9.9 ms, then 100 µs spin", &mut || {
        std::thread::sleep(Duration::from_micros(9900));
        let until = now_ns() + 100_000;
        while now_ns() < until {
            std::hint::spin_loop();
        }
    });
    let mut m2 = MasterStage::new(&config.master, config.run.seed, GloveInput::Synthetic).unwrap();
    let mut t2 = 1_000_000_000u64;
    for _ in 0..100 {
        t2 += 10_000_000;
        m2.tick(t2).unwrap();
    }
    let second = run("asleep 10 ms, other stage ticked", &mut || {
        std::thread::sleep(Duration::from_millis(10));
        t2 += 10_000_000;
        black_box(m2.tick(t2).unwrap());
    });
    println!("ratio p50 second / warm: {:.2}", second / warm);
    println!("ratio p50 asleep / warm: {:.2}", slept / warm);
    println!("ratio p50 swept / warm: {:.2}", swept / warm);
    println!("ratio p50 asleep-then-spin / warm: {:.2}", spun / warm);
}
