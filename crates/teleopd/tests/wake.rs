//! The event-driven wake-up the link and slave loops use: a `Waker` in one
//! node ends another's `WakeListener::wait_until` long before its deadline,
//! and without one the wait lasts until the deadline, in both wait modes
//! (blocked and spinning). (Functional checks
//! with wide margins; the latency itself is measured in `benches/ipc_hop`.)

use std::time::{Duration, Instant};

use teleopd::clock::now_ns;
use teleopd::transport::{Transport, WaitMode};

#[test]
fn a_waker_ends_a_wait_and_the_wait_otherwise_lasts() {
    for mode in [WaitMode::Event, WaitMode::Spin] {
        wait_in(mode);
    }
}

fn wait_in(mode: WaitMode) {
    let t = Transport::new("wake-test", "test_wake").unwrap();
    let mut listener = t.wake_listener("wake-test", mode).unwrap();

    // no wake: waits until the deadline given (200 ms), in few waits (not a spin)
    let start = Instant::now();
    let deadline = now_ns() + 200_000_000;
    let mut waits = 0;
    while now_ns() < deadline {
        assert!(!listener.wait_until(deadline), "{mode:?}: woken with no waker");
        waits += 1;
    }
    assert!(start.elapsed() >= Duration::from_millis(200));
    assert!(waits < 20, "{mode:?}: {waits} waits");
    // a deadline already past returns at once
    assert!(!listener.wait_until(now_ns() - 1));

    // woken from another thread's node after 50 ms: returns long before its 10 s deadline
    let waker_thread = std::thread::spawn(|| {
        let other = Transport::new("wake-test-peer", "test_wake").unwrap();
        let w = other.waker("wake-test").unwrap();
        std::thread::sleep(Duration::from_millis(50));
        w.wake();
        std::thread::sleep(Duration::from_millis(200)); // keep the notifier until it was seen
    });
    let start = Instant::now();
    let deadline = now_ns() + 10_000_000_000;
    let mut woken = false;
    while !woken && now_ns() < deadline {
        woken = listener.wait_until(deadline);
    }
    let took = start.elapsed();
    waker_thread.join().unwrap();
    assert!(woken, "{mode:?}: not woken within 10 s");
    assert!(took >= Duration::from_millis(40) && took < Duration::from_secs(5), "{mode:?}: {took:?}");
    drop(t);
}
