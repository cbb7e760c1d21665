//! One iceoryx2 hop between two processes, p50/p99: a child process
//! publishes an `Intent` stamped with CLOCK_MONOTONIC every millisecond;
//! this process busy-polls its subscriber and takes `now − stamp`. For
//! comparison, the same measurement over a `std::sync::mpsc` channel between
//! two threads of one process, in the same run.
//!
//! Then the hop as the daemon's event-driven stages take it: the child
//! also wakes this process (`Waker`), which waits in
//! `WakeListener::wait_until`, blocked on the event until it comes; no
//! busy-polling (the receiver's CPU time per sample is printed to show it).
//!
//! Last, iceoryx2's own way of measuring a hop: ping-pong, both processes
//! busy-polling and hot, half of each round trip (no gaps, no sleeps).
//!
//! `cargo bench -p telehand-benches --bench ipc_hop` (`GAP_MS=10` sends
//! every 10 ms instead of every 1 ms, the glove period: colder caches).

use std::time::Duration;

use telehand_msgs::{Intent, services};
use teleopd::clock::{Window, now_ns};
use teleopd::transport::Transport;

const N: usize = 5000;
const NAMESPACE: &str = "bench_hop";

fn gap() -> Duration {
    Duration::from_millis(std::env::var("GAP_MS").ok().and_then(|v| v.parse().ok()).unwrap_or(1))
}

fn publisher(wake: bool) {
    let t = Transport::new("bench-pub", NAMESPACE).unwrap();
    let p = t.publisher::<Intent>(services::INTENT_TX).unwrap();
    let waker = t.waker("bench-sub").unwrap();
    p.handshake(1, Duration::from_secs(10), &std::sync::atomic::AtomicBool::new(false)).unwrap();
    for seq in 0..N as u64 {
        std::thread::sleep(gap());
        let mut i = Intent::default();
        i.header.seq = seq;
        i.header.stamp_ns = now_ns();
        p.send(i).unwrap();
        if wake {
            waker.wake();
        }
    }
}

/// CPU time of this process so far (ns).
fn cpu_ns() -> u64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes into the timespec we own.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// One line of figures; `cpu_ns` 0 leaves the CPU column out.
fn report(name: &str, w: &mut Window, cpu_ns: u64) {
    let cpu = if cpu_ns == 0 {
        String::new()
    } else {
        format!("receiver CPU {:>6.1} µs/sample   ", cpu_ns as f64 * 1e-3 / w.len() as f64)
    };
    println!(
        "{name:<28} p50 {:>7.2} µs   p90 {:>7.2} µs   p99 {:>7.2} µs   max {:>8.2} µs   {cpu}(n = {})",
        w.percentile(50.0) * 1e-3,
        w.percentile(90.0) * 1e-3,
        w.percentile(99.0) * 1e-3,
        w.percentile(100.0) * 1e-3,
        w.len()
    );
}

fn spawn_publisher(role: &str) -> std::process::Child {
    std::process::Command::new(std::env::current_exe().unwrap()).env("TELEHAND_BENCH_ROLE", role).spawn().unwrap()
}

/// Round trips of the ping-pong.
const PINGS: usize = 20_000;

/// The ping-pong's other end: sends every sample back at once.
fn echo() {
    let t = Transport::new("bench-echo", NAMESPACE).unwrap();
    let sub = t.subscriber::<Intent>(services::INTENT_TX).unwrap();
    let back = t.publisher::<Intent>(services::INTENT_RX).unwrap();
    back.handshake(1, Duration::from_secs(10), &std::sync::atomic::AtomicBool::new(false)).unwrap();
    let mut n = 0;
    while n < PINGS {
        n += sub.drain(|i| back.send(i).unwrap()).unwrap();
        std::hint::spin_loop();
    }
}

fn main() {
    match std::env::var("TELEHAND_BENCH_ROLE").as_deref() {
        Ok("publisher") => return publisher(false),
        Ok("publisher-wake") => return publisher(true),
        Ok("echo") => return echo(),
        _ => {}
    }
    teleopd::clock::precise_timers();
    let t = Transport::new("bench-sub", NAMESPACE).unwrap();
    let sub = t.subscriber::<Intent>(services::INTENT_TX).unwrap();
    let mut listener = t.wake_listener("bench-sub", teleopd::transport::WaitMode::Event).unwrap();

    // iceoryx2 across processes, busy-polled.
    let mut child = spawn_publisher("publisher");
    let mut polled = Window::new(N);
    let deadline = now_ns() + 60_000_000_000;
    let cpu0 = cpu_ns();
    while polled.len() < N && now_ns() < deadline {
        sub.drain(|i| polled.push((now_ns() - i.header.stamp_ns) as f64)).unwrap();
        std::hint::spin_loop();
    }
    let polled_cpu = cpu_ns() - cpu0;
    child.wait().unwrap();
    report("iceoryx2 hop, busy-polled", &mut polled, polled_cpu);

    // The same, woken as the daemon's link and slave are.
    let mut child = spawn_publisher("publisher-wake");
    let mut woken = Window::new(N);
    let deadline = now_ns() + 60_000_000_000;
    let cpu0 = cpu_ns();
    while woken.len() < N && now_ns() < deadline {
        listener.wait_until(deadline);
        sub.drain(|i| woken.push((now_ns() - i.header.stamp_ns) as f64)).unwrap();
    }
    let woken_cpu = cpu_ns() - cpu0;
    child.wait().unwrap();
    report("iceoryx2 hop, woken", &mut woken, woken_cpu);

    // mpsc between threads, busy-polled.
    let (tx, rx) = std::sync::mpsc::channel::<u64>();
    let h = std::thread::spawn(move || {
        for _ in 0..N {
            std::thread::sleep(gap());
            tx.send(now_ns()).unwrap();
        }
    });
    let mut m = Window::new(N);
    let cpu0 = cpu_ns();
    for _ in 0..N {
        loop {
            if let Ok(stamp) = rx.try_recv() {
                m.push((now_ns() - stamp) as f64);
                break;
            }
            std::hint::spin_loop();
        }
    }
    let m_cpu = cpu_ns() - cpu0; // both threads: the sender's share is small
    h.join().unwrap();
    report("std mpsc hop (threads)", &mut m, m_cpu);

    // Ping-pong: half of each round trip, both ends hot and busy-polling.
    drop(listener);
    drop(sub);
    let ping = t.publisher::<Intent>(services::INTENT_TX).unwrap();
    let pong = t.subscriber::<Intent>(services::INTENT_RX).unwrap();
    let mut child = spawn_publisher("echo");
    ping.handshake(1, Duration::from_secs(10), &std::sync::atomic::AtomicBool::new(false)).unwrap();
    let mut half = Window::new(PINGS);
    let deadline = now_ns() + 60_000_000_000;
    while half.len() < PINGS && now_ns() < deadline {
        let mut i = Intent::default();
        i.header.stamp_ns = now_ns();
        ping.send(i).unwrap();
        let mut got = 0;
        while got == 0 && now_ns() < deadline {
            got = pong.drain(|i| half.push((now_ns() - i.header.stamp_ns) as f64 / 2.0)).unwrap();
        }
    }
    child.wait().unwrap();
    report("iceoryx2 ping-pong, RTT / 2", &mut half, 0);

    // The same ping-pong between two threads over mpsc.
    let (tx, rx) = std::sync::mpsc::channel::<u64>();
    let (back_tx, back_rx) = std::sync::mpsc::channel::<u64>();
    let h = std::thread::spawn(move || {
        for _ in 0..PINGS {
            let v = loop {
                if let Ok(v) = rx.try_recv() {
                    break v;
                }
                std::hint::spin_loop();
            };
            back_tx.send(v).unwrap();
        }
    });
    let mut mhalf = Window::new(PINGS);
    for _ in 0..PINGS {
        tx.send(now_ns()).unwrap();
        let stamp = loop {
            if let Ok(v) = back_rx.try_recv() {
                break v;
            }
            std::hint::spin_loop();
        };
        mhalf.push((now_ns() - stamp) as f64 / 2.0);
    }
    h.join().unwrap();
    report("std mpsc ping-pong, RTT / 2", &mut mhalf, 0);
    println!("ratio p99 ping-pong iceoryx2 / mpsc: {:.2}", half.percentile(99.0) / mhalf.percentile(99.0));

    println!("ratio p50 iceoryx2 / mpsc: {:.2}", polled.percentile(50.0) / m.percentile(50.0));
    println!("ratio p50 woken / busy-polled: {:.2}", woken.percentile(50.0) / polled.percentile(50.0));
    println!("ratio p99 busy-polled / mpsc: {:.2}", polled.percentile(99.0) / m.percentile(99.0));
}
