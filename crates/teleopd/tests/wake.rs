//! The event-driven wake-up the link and slave loops use: a `Waker` in one
//! process ends another's `RateLoop::park_until` long before its deadline,
//! and without one the park lasts until the deadline. (Functional checks
//! with wide margins; the latency itself is measured in `benches/ipc_hop`.)

use std::time::{Duration, Instant};

use teleopd::clock::{RateLoop, now_ns};
use teleopd::transport::{Transport, WakeThread};

#[test]
fn a_waker_ends_a_park_and_the_park_otherwise_lasts() {
    let t = Transport::new("wake-test", "test_wake").unwrap();
    let _listening = WakeThread::spawn("wake-test", std::thread::current()).unwrap();
    let mut rate = RateLoop::new(0.1);
    assert!(rate.take_tick(now_ns()).is_some()); // the first tick is due at once; the next in 10 s

    // no wake: parks until the deadline given (200 ms), in few parks (not a spin)
    let start = Instant::now();
    let deadline = now_ns() + 200_000_000;
    let mut parks = 0;
    while now_ns() < deadline {
        rate.park_until(deadline);
        parks += 1;
    }
    assert!(start.elapsed() >= Duration::from_millis(200));
    assert!(parks < 20, "{parks} parks");

    // woken from another thread's node after 50 ms: returns long before its 10 s tick
    let waker_thread = std::thread::spawn(|| {
        let other = Transport::new("wake-test-peer", "test_wake").unwrap();
        let w = other.waker("wake-test").unwrap();
        std::thread::sleep(Duration::from_millis(50));
        w.wake();
        std::thread::sleep(Duration::from_millis(200)); // keep the notifier until it was seen
    });
    let start = Instant::now();
    // (a peer's notifier coming up may wake it early, as may a spurious
    // unpark; the loops treat those as a poll, and so does this)
    let mut parks = 0;
    while start.elapsed() < Duration::from_millis(30) {
        rate.park_until(u64::MAX);
        parks += 1;
    }
    let took = start.elapsed();
    assert!(parks < 20, "{parks} parks");
    waker_thread.join().unwrap();
    assert!(took >= Duration::from_millis(40) && took < Duration::from_secs(5), "{took:?}");
    drop(t);
}
