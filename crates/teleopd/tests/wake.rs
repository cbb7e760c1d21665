//! The event-driven wake-up the link and slave loops use: a `Waker` in one
//! node ends another's `WakeListener::wait_until` long before its deadline,
//! and without one the wait lasts until the deadline, in both wait modes
//! (blocked and spinning). Functional checks only (woken or not, never
//! how fast): the latency is measured in `benches/ipc_hop`.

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
    // Not before the waker woke it (50 ms after the wait began).
    assert!(took >= Duration::from_millis(40), "{mode:?}: {took:?}");
    drop(t);
}

/// The master's wait also ends when its UDP glove's socket turns readable,
/// and says which of the two ended it.
#[test]
fn a_readable_descriptor_ends_a_wait_too() {
    use std::os::fd::AsRawFd as _;
    let t = Transport::new("wake-fd-test", "test_wake_fd").unwrap();
    let mut listener = t.wake_listener("wake-fd-test", WaitMode::Event).unwrap();
    let rx = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let to = rx.local_addr().unwrap();
    // Nothing sent: the wait lasts to its deadline, nothing readable.
    assert_eq!(listener.wait_until_or_readable(now_ns() + 50_000_000, Some(rx.as_raw_fd())), (false, false));
    let sender = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(50));
        std::net::UdpSocket::bind("127.0.0.1:0").unwrap().send_to(b"glove", to).unwrap();
    });
    let deadline = now_ns() + 10_000_000_000;
    let mut got = (false, false);
    while !got.1 && now_ns() < deadline {
        got = listener.wait_until_or_readable(deadline, Some(rx.as_raw_fd()));
    }
    sender.join().unwrap();
    assert_eq!(got, (false, true), "the socket, not a waker, ended the wait");
    // Polled, never read: the datagram is still there.
    let mut buf = [0u8; 16];
    assert_eq!(rx.recv(&mut buf).unwrap(), 5);
    drop(t);
}
