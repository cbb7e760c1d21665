//! One iceoryx2 hop between two processes, p50/p99: a child process
//! publishes an `Intent` stamped with CLOCK_MONOTONIC every millisecond;
//! this process busy-polls its subscriber and takes `now − stamp`. For
//! comparison, the same measurement over a `std::sync::mpsc` channel between
//! two threads of one process, in the same run.
//!
//! Then the hop as the daemon's event-driven stages take it: the child
//! also wakes this process (`Waker`), whose `WakeThread` unparks the main
//! thread parked in `RateLoop::park_until`; no busy-polling.
//!
//! `cargo bench -p telehand-benches --bench ipc_hop` (`GAP_MS=10` sends
//! every 10 ms instead of every 1 ms, the glove period: colder caches).

use std::time::Duration;

use telehand_msgs::{Intent, services};
use teleopd::clock::{Window, now_ns};
use teleopd::transport::Transport;

const N: usize = 5000;
const NAMESPACE: &str = "bench_hop";

fn publisher(wake: bool) {
    let t = Transport::new("bench-pub", NAMESPACE).unwrap();
    let p = t.publisher::<Intent>(services::INTENT_TX).unwrap();
    let waker = t.waker("bench-sub").unwrap();
    p.handshake(1, Duration::from_secs(10), &|| false).unwrap();
    let gap: u64 = std::env::var("GAP_MS").ok().and_then(|v| v.parse().ok()).unwrap_or(1);
    for seq in 0..N as u64 {
        std::thread::sleep(Duration::from_millis(gap));
        let mut i = Intent::default();
        i.header.seq = seq;
        i.header.stamp_ns = now_ns();
        p.send(i).unwrap();
        if wake {
            waker.wake();
        }
    }
}

fn report(name: &str, w: &mut Window) {
    println!(
        "{name:<28} p50 {:>8.2} µs   p99 {:>8.2} µs   max {:>8.2} µs   (n = {})",
        w.percentile(50.0) * 1e-3,
        w.percentile(99.0) * 1e-3,
        w.percentile(100.0) * 1e-3,
        w.len()
    );
}

fn main() {
    match std::env::var("TELEHAND_BENCH_ROLE").as_deref() {
        Ok("publisher") => return publisher(false),
        Ok("publisher-wake") => return publisher(true),
        _ => {}
    }
    teleopd::clock::precise_timers();
    // iceoryx2 across processes.
    let t = Transport::new("bench-sub", NAMESPACE).unwrap();
    let sub = t.subscriber::<Intent>(services::INTENT_TX).unwrap();
    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .env("TELEHAND_BENCH_ROLE", "publisher")
        .spawn()
        .unwrap();
    let mut w = Window::new(N);
    let mut got = 0;
    let deadline = now_ns() + 60_000_000_000;
    while got < N && now_ns() < deadline {
        sub.drain(|i| {
            w.push((now_ns() - i.header.stamp_ns) as f64);
            got += 1;
        })
        .unwrap();
        std::hint::spin_loop();
    }
    child.wait().unwrap();
    report("iceoryx2 hop (processes)", &mut w);

    // The same, woken instead of busy-polling (the daemon's stages).
    let woken = teleopd::transport::WakeThread::spawn("bench-sub", std::thread::current()).unwrap();
    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .env("TELEHAND_BENCH_ROLE", "publisher-wake")
        .spawn()
        .unwrap();
    let rate = teleopd::clock::RateLoop::new(1.0); // its tick (1 s) never comes first
    let mut e = Window::new(N);
    let mut got = 0;
    let deadline = now_ns() + 60_000_000_000;
    while got < N && now_ns() < deadline {
        rate.park_until(u64::MAX);
        sub.drain(|i| {
            e.push((now_ns() - i.header.stamp_ns) as f64);
            got += 1;
        })
        .unwrap();
    }
    child.wait().unwrap();
    drop(woken);
    report("iceoryx2 hop, woken", &mut e);

    // mpsc between threads, the same way.
    let (tx, rx) = std::sync::mpsc::channel::<u64>();
    let h = std::thread::spawn(move || {
        for _ in 0..N {
            std::thread::sleep(Duration::from_millis(1));
            tx.send(now_ns()).unwrap();
        }
    });
    let mut m = Window::new(N);
    for _ in 0..N {
        loop {
            if let Ok(stamp) = rx.try_recv() {
                m.push((now_ns() - stamp) as f64);
                break;
            }
            std::hint::spin_loop();
        }
    }
    h.join().unwrap();
    report("std mpsc hop (threads)", &mut m);
    println!("ratio p50 iceoryx2 / mpsc: {:.2}", w.percentile(50.0) / m.percentile(50.0));
    println!("ratio p50 woken / busy-polled: {:.2}", e.percentile(50.0) / w.percentile(50.0));
}
