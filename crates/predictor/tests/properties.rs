//! Property tests: offset invariance and finiteness of the networks on
//! random windows (the one-channel models of `models/per-axis/`; the
//! three-axis ones in `tests/intent.rs`); exactness of the analytic
//! baselines on random ramps.

use std::path::PathBuf;

use proptest::prelude::*;
use telehand_predictor::{AttentionCnn, ConstantVelocity, Kalman, KalmanConfig, Lstm, Predictor};

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/per-axis")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn networks_are_offset_invariant_and_finite(
        w in prop::collection::vec(-0.5f64..0.5, 20),
        off in -10.0f64..10.0,
    ) {
        let mut a = AttentionCnn::from_file(models().join("attention_cnn.safetensors")).unwrap();
        let mut l = Lstm::from_file(models().join("lstm.safetensors")).unwrap();
        let mut base = [0.0; 20];
        let mut moved = [0.0; 20];
        let shifted: Vec<f64> = w.iter().map(|x| x + off).collect();
        a.forward(&w, &mut base);
        a.forward(&shifted, &mut moved);
        for (b, m) in base.iter().zip(&moved) {
            prop_assert!(b.is_finite() && m.is_finite());
            prop_assert!((m - off - b).abs() < 1e-5, "attention-CNN: {} vs {}", m - off, b);
        }
        l.forward(&w, &mut base);
        l.forward(&shifted, &mut moved);
        for (b, m) in base.iter().zip(&moved) {
            prop_assert!((m - off - b).abs() < 1e-5, "LSTM: {} vs {}", m - off, b);
        }
    }

    #[test]
    fn analytic_baselines_extrapolate_ramps(start in -3.0f64..3.0, slope in -0.05f64..0.05, k in 2usize..16) {
        let mut cv = ConstantVelocity::new(k, 20).unwrap();
        let mut kf = Kalman::new(KalmanConfig { process_noise: 1e-6, ..KalmanConfig::default() }).unwrap();
        for i in 0..400u64 {
            let x = start + slope * i as f64;
            cv.push(i, x).unwrap();
            kf.push(i, x).unwrap();
        }
        for m in 1..=20 {
            let truth = start + slope * (399 + m) as f64;
            prop_assert!((cv.predict(m).unwrap() - truth).abs() < 1e-9);
            prop_assert!((kf.predict(m).unwrap() - truth).abs() < 1e-6);
        }
    }
}
