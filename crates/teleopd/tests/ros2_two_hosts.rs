//! Operator and robot on two hosts: scripts/two_hosts.sh puts `teleopd run`
//! (master + link) and `teleopd run` (slave + link) in two network
//! namespaces joined by a veth pair and carries intent and hand state over
//! DDS between them; the script removes the namespaces on exit. Without
//! root or iproute2 the script says so and runs the same over loopback.
//! Real `tc netem` delay is asked for on the veth; where the kernel has no
//! sch_netem the script reports the refusal and the run goes on without it.

use std::process::Command;

#[test]
fn intent_flows_master_to_slave_over_dds_between_two_namespaces() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let out = Command::new("bash")
        .arg(format!("{root}/scripts/two_hosts.sh"))
        .args(["5", "ideal"])
        .env("TELEOPD", env!("CARGO_BIN_EXE_teleopd"))
        .env("NETEM", "delay 20ms 2.5ms")
        .output()
        .expect("running scripts/two_hosts.sh");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    eprintln!("{text}");
    assert!(out.status.success(), "two_hosts.sh failed");
    let summary = text.lines().find(|l| l.starts_with("two_hosts: mode=")).expect("summary line");
    assert!(summary.contains("mode=netns") || text.contains("running over loopback"), "{summary}");
    assert!(text.contains("tc netem") || summary.contains("mode=loopback"), "netem asked for and answered");
    // The namespaces are gone.
    let names = text.lines().find_map(|l| l.strip_prefix("two_hosts: namespaces ")).expect("namespace names");
    if let Ok(list) = Command::new("ip").args(["netns", "list"]).output() {
        let list = String::from_utf8_lossy(&list.stdout);
        for ns in names.split_whitespace() {
            assert!(!list.contains(ns), "namespace {ns} left behind: {list}");
        }
    }
}
