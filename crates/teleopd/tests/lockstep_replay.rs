//! The simulated-clock pipeline closes the loop, is deterministic, and a
//! replay of its recorded glove stream reproduces its outputs bit for bit.

use telehand_glove::McapReplay;
use telehand_msgs::{HandState, Intent, Wire, services};
use teleopd::config::Config;
use teleopd::lockstep;
use teleopd::pipeline::GloveInput;
use teleopd::recorder::read_topic;

fn bits<T: Wire>(v: &[(u64, T)]) -> Vec<(u64, Vec<u8>)> {
    v.iter().map(|(t, m)| (*t, m.to_bytes().to_vec())).collect()
}

#[test]
fn replay_of_a_recording_is_bit_identical() {
    let dir = tempfile::tempdir().unwrap();
    let config = Config::default();
    let first = dir.path().join("first.mcap");
    let summary = lockstep::run(&config, GloveInput::Synthetic, 4.0, Some(&first)).unwrap();
    assert!(summary.slave_applied > 300, "{summary:?}");
    assert!(summary.tracking_rms_rad.is_finite());
    assert!(summary.link_delay_ms.0 > 15.0 && summary.link_delay_ms.0 < 25.0, "5g one-way ≈ 20 ms: {summary:?}");

    let replay = McapReplay::open(&first).unwrap();
    assert!(replay.len() >= 399, "{} glove samples", replay.len());
    let second = dir.path().join("second.mcap");
    lockstep::run(&config, GloveInput::Recorded(Box::new(replay)), 4.0, Some(&second)).unwrap();

    for topic in [services::INTENT_TX, services::INTENT_RX] {
        let a = read_topic::<Intent>(&first, topic).unwrap();
        let b = read_topic::<Intent>(&second, topic).unwrap();
        assert!(!a.is_empty());
        assert_eq!(bits(&a), bits(&b), "{topic} differs");
    }
    for topic in [services::HAND_STATE_TX, services::HAND_STATE_RX] {
        let a = read_topic::<HandState>(&first, topic).unwrap();
        let b = read_topic::<HandState>(&second, topic).unwrap();
        assert!(!a.is_empty());
        assert_eq!(bits(&a), bits(&b), "{topic} differs");
    }
}

#[test]
fn the_slave_never_applies_an_older_intent() {
    // wan-lossy reorders and duplicates: intents arrive out of order, and the
    // intent each hand state says it applied never goes back.
    let mut config = Config::default();
    config.link.to_robot = "wan-lossy".into();
    let (mut arrived, mut applied) = (Vec::new(), Vec::new());
    let mut newest = None;
    let s = lockstep::run_observed(&config, GloveInput::Synthetic, 3.0, None, |e| match e {
        lockstep::Event::IntentArrived(i, _) => {
            arrived.push(i.header.seq);
            newest = newest.max(Some(i.header.seq));
        }
        // each state: the intent it applied, and the newest that had arrived
        lockstep::Event::HandState(h) if h.intent_stamp_ns > 0 => applied.push((h.intent_seq, newest)),
        _ => {}
    })
    .unwrap();
    let late = arrived.windows(2).filter(|w| w[1] <= w[0]).count();
    assert!(late > 0, "wan-lossy must reorder or duplicate something: {s:?}");
    assert!(s.slave_rejected > 0 && s.slave_applied > 0, "{s:?}");
    assert!(applied.len() > 100, "{} hand states with an intent", applied.len());
    if let Some(w) = applied.windows(2).find(|w| w[1].0 < w[0].0) {
        panic!("the slave went back from intent {} to {}", w[0].0, w[1].0);
    }
    // it applies only what has arrived, and it keeps up: by each state it
    // applies the newest intent that had arrived by the state before
    for w in applied.windows(2) {
        assert!(Some(w[1].0) <= w[1].1, "applied {} before it arrived", w[1].0);
        assert!(Some(w[1].0) >= w[0].1, "applied {} with {:?} arrived", w[1].0, w[0].1);
    }
}
