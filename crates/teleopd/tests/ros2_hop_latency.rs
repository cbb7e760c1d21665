//! Latency of one DDS hop (ros2-client over UDP loopback) beside one
//! iceoryx2 hop (shared memory), measured the same way in the same run: a
//! child process publishes an `Intent` stamped with CLOCK_MONOTONIC every
//! millisecond, this process polls its subscriber and takes `now − stamp`.
//! A measurement, not a check (no time is asserted), so it is ignored by
//! default; BENCHMARKS.md ("ROS 2") quotes it:
//!
//! `cargo test --release -p teleopd --test ros2_hop_latency -- --ignored --nocapture`

use std::process::Command;
use std::time::Duration;

use telehand_msgs::{Intent, services};
use teleopd::bridge::dds::{self, RosNode, TopicSpec};
use teleopd::bridge::{DdsConfig, HopFrame};
use teleopd::clock::{Window, now_ns};
use teleopd::transport::Transport;

const N: usize = 3000;
const TEST: &str = "dds_hop_latency_beside_iceoryx2";
const TOPIC: &str = "/telehand_bench/intent";

fn dds_config() -> DdsConfig {
    DdsConfig { domain_id: 150 + (std::process::id() % 50) as u16, ..DdsConfig::default() }
}

fn spec(kind: &str) -> TopicSpec {
    if kind == "best-effort" {
        TopicSpec { qos: dds::QosClass::SensorData, ..dds::INTENT_HOP }
    } else {
        dds::INTENT_HOP
    }
}

fn child(role: &str) -> std::process::Child {
    Command::new(std::env::current_exe().unwrap())
        .args(["--exact", TEST, "--ignored", "--nocapture"])
        .env("TELEHAND_HOP_ROLE", role)
        .env("TELEHAND_HOP_DOMAIN", dds_config().domain_id.to_string())
        .spawn()
        .unwrap()
}

fn publish_iceoryx2() {
    let t = Transport::new("hop-pub", "ros2hop").unwrap();
    let p = t.publisher::<Intent>(services::INTENT_TX).unwrap();
    p.handshake(1, Duration::from_secs(20), &std::sync::atomic::AtomicBool::new(false)).unwrap();
    for seq in 0..N as u64 {
        std::thread::sleep(Duration::from_millis(1));
        p.send(Intent { header: telehand_msgs::Header { seq, stamp_ns: now_ns() }, ..Intent::default() }).unwrap();
    }
}

fn publish_dds(kind: &str) {
    let domain = std::env::var("TELEHAND_HOP_DOMAIN").unwrap().parse().unwrap();
    let mut node = RosNode::open(&DdsConfig { domain_id: domain, ..DdsConfig::default() }, "hop_pub").unwrap();
    let p = node.publisher::<HopFrame<Intent>>(TOPIC, &spec(kind)).unwrap();
    let start = now_ns();
    while node.subscriptions_of(&p) == 0 && now_ns() - start < 20_000_000_000 {
        std::thread::sleep(Duration::from_millis(10));
    }
    // Let the reader side finish matching too.
    std::thread::sleep(Duration::from_millis(500));
    for seq in 0..N as u64 {
        std::thread::sleep(Duration::from_millis(1));
        let mut i = Intent::default();
        i.header.seq = seq;
        let _ = p.publish(HopFrame { sent_ns: now_ns(), msg: i });
    }
}

fn report(name: &str, w: &mut Window, got: usize) {
    println!(
        "{name:<34} p50 {:>8.1} µs   p99 {:>8.1} µs   max {:>9.1} µs   received {got} of {N}",
        w.percentile(50.0) * 1e-3,
        w.percentile(99.0) * 1e-3,
        w.percentile(100.0) * 1e-3,
    );
}

#[test]
#[ignore = "a measurement; run with --release --ignored --nocapture"]
fn dds_hop_latency_beside_iceoryx2() {
    match std::env::var("TELEHAND_HOP_ROLE").as_deref() {
        Ok("iceoryx2") => return publish_iceoryx2(),
        Ok(kind @ ("reliable" | "best-effort")) => return publish_dds(kind),
        _ => {}
    }
    println!("one hop, {N} intents at 1 kHz, publisher in a child process, subscriber polled by this one");
    {
        let t = Transport::new("hop-sub", "ros2hop").unwrap();
        let sub = t.subscriber::<Intent>(services::INTENT_TX).unwrap();
        let mut c = child("iceoryx2");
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
        c.wait().unwrap();
        report("iceoryx2 hop (shared memory)", &mut w, got);
    }
    for kind in ["reliable", "best-effort"] {
        let mut node = RosNode::open(&dds_config(), "hop_sub").unwrap();
        let sub = node.subscription::<HopFrame<Intent>>(TOPIC, &spec(kind)).unwrap();
        let mut c = child(kind);
        let mut w = Window::new(N);
        let mut got = 0;
        let mut last_seq = None;
        let deadline = now_ns() + 60_000_000_000;
        loop {
            while let Some((f, _)) = sub.take().unwrap() {
                w.push((now_ns() - f.sent_ns) as f64);
                got += 1;
                last_seq = Some(f.msg.header.seq);
            }
            if last_seq == Some(N as u64 - 1) || now_ns() > deadline || c.try_wait().unwrap().is_some() {
                break;
            }
            std::hint::spin_loop();
        }
        // Late samples after the child exits.
        std::thread::sleep(Duration::from_millis(50));
        while let Some((f, _)) = sub.take().unwrap() {
            w.push((now_ns() - f.sent_ns) as f64);
            got += 1;
        }
        c.wait().unwrap();
        report(&format!("DDS hop ({kind}, UDP loopback)"), &mut w, got);
    }
}
