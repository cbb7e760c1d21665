//! Determinism, MCAP replay, the UDP bridge, the dataset.

use std::collections::BTreeMap;
use std::net::UdpSocket;

use telehand_glove::prelude::*;
use telehand_glove::*;
use telehand_msgs::GloveSample;

fn run(seed: u64) -> Vec<GloveSample> {
    let task = TaskSpec::new(Axis::Z).with_duration(2.0);
    let mut op =
        Operator::new(OperatorProfile::by_name("noisy").unwrap(), ObjectSpec::new(Shape::Cylinder, 0.06), task, seed)
            .unwrap();
    let mut v = Vec::new();
    while let Some(s) = op.next_sample().unwrap() {
        v.push(s);
    }
    v
}

#[test]
fn operator_is_deterministic_bit_for_bit() {
    let (a, b, c) = (run(11), run(11), run(12));
    assert_eq!(a.len(), 200);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.header, y.header);
        for i in 0..11 {
            assert_eq!(x.encoders[i].to_bits(), y.encoders[i].to_bits());
        }
        for i in 0..3 {
            assert_eq!(x.truth_rotation[i].to_bits(), y.truth_rotation[i].to_bits());
        }
    }
    assert!(a.iter().zip(&c).any(|(x, y)| x.encoders != y.encoders));
}

#[test]
fn samples_are_valid_quantised_and_timed_at_the_rate() {
    let v = run(3);
    let m = telehand_kinematics::Model::from_urdf_str(GLOVE_URDF).unwrap();
    let (lo, hi) = (m.lower_limits(), m.upper_limits());
    for (k, s) in v.iter().enumerate() {
        assert!(s.validate().is_ok());
        assert_eq!(s.header.stamp_ns, k as u64 * 10_000_000);
        for i in 0..11 {
            assert!(s.encoders[i] >= lo[i] - 1e-12 && s.encoders[i] <= hi[i] + 1e-12);
            let step = (hi[i] - lo[i]) / 4095.0;
            let level = (s.encoders[i] - lo[i]) / step;
            assert!((level - level.round()).abs() < 1e-6, "encoder {i} not on a 12-bit level");
        }
    }
    // The object angle follows move-and-wait: it is still for a while.
    let still = v.windows(2).filter(|w| (w[1].truth_rotation[2] - w[0].truth_rotation[2]).abs() < 2e-3).count();
    assert!(still > 20);
}

#[test]
fn the_profile_starts_slow_and_ends_slow() {
    let s = |t: f64| profile_shape(t, 1.5);
    assert_eq!(s(0.0), 0.0);
    assert!((s(1.0) - 1.0).abs() < 1e-12);
    // Less progress in the first fifth than in the last fifth lost: slow start.
    assert!(s(0.2) < 1.0 - s(0.8));
    assert!(s(0.6) - s(0.4) > 0.3); // the surge
}

#[test]
fn there_are_enough_profiles_and_objects() {
    assert!(OperatorProfile::named().len() >= 6);
    let objects = ObjectSpec::catalogue();
    for shape in [Shape::Cube, Shape::Cylinder, Shape::Sphere] {
        assert!(objects.iter().filter(|o| o.shape == shape).count() >= 3);
    }
    assert!(objects.iter().all(|o| (0.04..=0.09).contains(&o.size)));
}

#[test]
fn bad_operator_configuration_is_rejected() {
    let p = OperatorProfile::by_name("steady").unwrap();
    let o = ObjectSpec::new(Shape::Cube, 0.05);
    assert!(Operator::new(p.clone(), o, TaskSpec::new(Axis::X).with_rate(0.0), 1).is_err());
    assert!(Operator::new(p.clone(), ObjectSpec::new(Shape::Cube, f64::NAN), TaskSpec::new(Axis::X), 1).is_err());
    let bad = OperatorProfile { peak_speed: -1.0, ..p };
    assert!(matches!(Operator::new(bad, o, TaskSpec::new(Axis::X), 1), Err(GloveError::Config { .. })));
}

/// A small MCAP writer in the daemon's format.
fn write_mcap(samples: &[GloveSample], extra_topic: bool) -> Vec<u8> {
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut w = mcap::Writer::new(&mut buf).unwrap();
        let schema = w.add_schema("telehand/GloveSample", "jsonschema", br#"{"type":"object"}"#).unwrap();
        let ch = w.add_channel(schema, telehand_msgs::services::GLOVE, "json", &BTreeMap::new()).unwrap();
        let other = w.add_channel(schema, "telehand/other", "json", &BTreeMap::new()).unwrap();
        for (k, s) in samples.iter().enumerate() {
            let h = mcap::records::MessageHeader {
                channel_id: ch,
                sequence: k as u32,
                log_time: s.header.stamp_ns,
                publish_time: s.header.stamp_ns,
            };
            w.write_to_known_channel(&h, &serde_json::to_vec(s).unwrap()).unwrap();
            if extra_topic {
                let h = mcap::records::MessageHeader { channel_id: other, ..h };
                w.write_to_known_channel(&h, b"{}").unwrap();
            }
        }
        w.finish().unwrap();
    }
    buf.into_inner()
}

#[test]
fn mcap_replay_gives_back_the_recorded_samples_exactly() {
    let v = run(5);
    let bytes = write_mcap(&v, true);
    let path = std::env::temp_dir().join(format!("telehand-glove-replay-{}.mcap", std::process::id()));
    std::fs::write(&path, &bytes).unwrap();
    let mut r = McapReplay::open(&path).unwrap();
    assert_eq!(r.len(), v.len());
    let mut k = 0;
    while let Some(s) = r.next_sample().unwrap() {
        assert_eq!(s, v[k]);
        assert_eq!(s.encoders[3].to_bits(), v[k].encoders[3].to_bits());
        k += 1;
    }
    assert!(r.is_exhausted());
    std::fs::remove_file(&path).ok();
}

#[test]
fn mcap_replay_reports_bad_files_and_records() {
    let e = McapReplay::open("/nonexistent/x.mcap").unwrap_err();
    assert!(matches!(e, GloveError::Io { .. }));
    assert!(matches!(McapReplay::from_bytes(b"not an mcap file", "t"), Err(GloveError::Mcap { .. })));
    // A record on the glove topic that is not a GloveSample.
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut w = mcap::Writer::new(&mut buf).unwrap();
        let schema = w.add_schema("telehand/GloveSample", "jsonschema", b"{}").unwrap();
        let ch = w.add_channel(schema, telehand_msgs::services::GLOVE, "json", &BTreeMap::new()).unwrap();
        let h = mcap::records::MessageHeader { channel_id: ch, sequence: 0, log_time: 0, publish_time: 0 };
        w.write_to_known_channel(&h, br#"{"header": 3}"#).unwrap();
        w.finish().unwrap();
    }
    let e = McapReplay::from_bytes(&buf.into_inner(), telehand_msgs::services::GLOVE).unwrap_err();
    assert!(matches!(e, GloveError::Record { index: 0, .. }), "{e}");
}

#[test]
fn udp_bridge_accepts_good_datagrams_and_counts_bad_ones() {
    let mut bridge = UdpGloveBridge::bind("127.0.0.1:0").unwrap();
    let to = bridge.local_addr().unwrap();
    let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
    let v = run(8);
    let good = |k: usize| encode_datagram(&v[k]);
    tx.send_to(&good(0), to).unwrap();
    let mut bad = good(1);
    bad[30] ^= 0x40; // flipped bit
    tx.send_to(&bad, to).unwrap();
    tx.send_to(&good(1)[..100], to).unwrap(); // short
    let mut magic = good(1);
    magic[0] = b'X';
    tx.send_to(&magic, to).unwrap();
    let mut ver = good(1);
    ver[4] = 9;
    let c = crc32(&ver[..112]);
    ver[112..].copy_from_slice(&c.to_le_bytes());
    tx.send_to(&ver, to).unwrap();
    let mut nan = v[1];
    nan.encoders[2] = f64::NAN;
    tx.send_to(&encode_datagram(&nan), to).unwrap();
    tx.send_to(&good(0), to).unwrap(); // duplicate
    tx.send_to(&good(2), to).unwrap();
    let mut got = Vec::new();
    // Loopback delivery is immediate but not synchronous: poll a while.
    for _ in 0..2000 {
        if let Some(s) = bridge.try_recv().unwrap() {
            got.push(s);
        }
        if bridge.counters().received == 8 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    while let Some(s) = bridge.try_recv().unwrap() {
        got.push(s);
    }
    assert_eq!(got.len(), 2);
    assert_eq!(got[0].encoders, v[0].encoders);
    assert_eq!(got[1].header, v[2].header);
    let c = bridge.counters();
    assert_eq!(
        (c.bad_checksum, c.bad_length, c.bad_magic, c.bad_version, c.non_finite, c.out_of_order, c.stale),
        (1, 1, 1, 1, 1, 1, 0),
        "{c:?}"
    );
    assert_eq!(c.dropped(), 6);
}

#[test]
fn datagram_round_trip_and_crc_reference_value() {
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    let s = run(1)[7];
    let d = decode_datagram(&encode_datagram(&s)).unwrap();
    assert_eq!(d.header, s.header);
    assert_eq!(d.encoders, s.encoders);
}

#[test]
fn dataset_splits_by_operator_and_object_and_serialises() {
    let spec = DatasetSpec { operators: 6, duration_s: 0.5, ..Default::default() };
    let seqs = spec.generate(|_| true).unwrap();
    // No operator and no object is in two splits: the test split holds
    // people and objects the model never saw.
    let mut operator_split = std::collections::HashMap::new();
    let mut object_split = std::collections::HashMap::new();
    for q in &seqs {
        let o = *operator_split.entry(q.operator).or_insert(q.split);
        assert_eq!(o, q.split, "operator {} is in {:?} and {:?}", q.operator, o, q.split);
        let b = *object_split.entry(q.object).or_insert(q.split);
        assert_eq!(b, q.split, "object {} is in {:?} and {:?}", q.object, b, q.split);
    }
    for split in Split::ALL {
        assert!(seqs.iter().any(|q| q.split == split));
        assert!(operator_split.values().any(|&s| s == split), "no operator in {split:?}");
        assert!(object_split.values().any(|&s| s == split), "no object in {split:?}");
    }
    let extra: Vec<Vec<[f64; 3]>> = seqs.iter().map(|q| vec![[0.5; 3]; q.samples.len()]).collect();
    let bytes = spec.to_safetensors(&seqs, &[("theta_est", extra)]).unwrap();
    let st = safetensors::SafeTensors::deserialize(&bytes).unwrap();
    let enc = st.tensor("test/encoders").unwrap();
    let n_test = seqs.iter().filter(|q| q.split == Split::Test).count();
    assert_eq!(enc.shape(), &[n_test, 50, 11]);
    assert_eq!(st.tensor("train/theta_est").unwrap().shape()[2], 3);
    let (_, meta) = safetensors::SafeTensors::read_metadata(&bytes).unwrap();
    let m = meta.metadata().as_ref().unwrap();
    assert_eq!(m["format"], "telehand-glove-dataset");
    assert!(m["operators"].contains("steady"));
}

/// Sends `datagrams` to `bridge` and takes them one by one at the receiver
/// times `at` (ns), as the daemon polls.
fn deliver(bridge: &mut UdpGloveBridge, datagrams: &[[u8; DATAGRAM_LEN]], at: &[u64]) -> Vec<Option<GloveSample>> {
    let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
    let to = bridge.local_addr().unwrap();
    let mut out = Vec::new();
    for (d, &now) in datagrams.iter().zip(at) {
        let before = bridge.counters().received;
        tx.send_to(d, to).unwrap();
        let mut got = None;
        for _ in 0..2000 {
            got = bridge.try_recv_at(now).unwrap();
            if got.is_some() || bridge.counters().received > before {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        out.push(got);
    }
    out
}

#[test]
fn udp_bridge_restamps_onto_the_receivers_clock_and_drops_late_and_old_datagrams() {
    const MS: u64 = 1_000_000;
    let mut bridge = UdpGloveBridge::bind("127.0.0.1:0").unwrap().with_max_age(30 * MS);
    let sample = |seq: u64, stamp_ms: u64| {
        let mut s = GloveSample::default();
        s.header.seq = seq;
        s.header.stamp_ns = stamp_ms * MS;
        s.encoders[0] = seq as f64;
        encode_datagram(&s)
    };
    // Sender's clock at 1000 s; receiver's at 5 s; transits 2, 1, 3, 45 ms, then a replay,
    // a reordered one, and one whose stamp went back under a new number.
    let sent = [sample(0, 1_000_000), sample(1, 1_000_010), sample(2, 1_000_020), sample(3, 1_000_030)];
    let at = [5_002 * MS, 5_011 * MS, 5_023 * MS, 5_075 * MS];
    let got = deliver(&mut bridge, &sent, &at);
    let stamps: Vec<Option<u64>> = got.iter().map(|g| g.map(|s| s.header.stamp_ns)).collect();
    // Offset = the fastest transit so far: 2 ms, then 1 ms.
    assert_eq!(stamps, [Some(5_002 * MS), Some(5_011 * MS), Some(5_021 * MS), None]);
    assert_eq!(bridge.counters().stale, 1, "45 ms in transit where 1 ms was seen: older than 30 ms");
    let late = deliver(
        &mut bridge,
        &[sample(1, 1_000_010), sample(4, 1_000_015), sample(5, 1_000_080), sample(6, 1_000_090)],
        &[5_080 * MS, 5_081 * MS, 5_082 * MS, 5_092 * MS],
    );
    assert_eq!(late.iter().map(Option::is_some).collect::<Vec<_>>(), [false, false, true, true]);
    assert_eq!(late[2].unwrap().encoders[0], 5.0);
    assert_eq!(bridge.counters().out_of_order, 2, "a replay and a stamp going back");
    // The sender restarts (numbers from 0 again) after a second of silence: followed.
    let again = deliver(&mut bridge, &[sample(0, 2_000_000)], &[7_000 * MS]);
    assert_eq!(again[0].map(|s| s.header.stamp_ns), Some(7_000 * MS));
    let drops = bridge.drops();
    assert_eq!((drops.malformed, drops.stale, drops.out_of_order), (0, 1, 2));
}
