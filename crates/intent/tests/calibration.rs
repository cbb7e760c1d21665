//! Calibration: the routine's fit recovers a known map from the
//! estimator's own output, files round-trip, and bad files are errors
//! that name the file and the key.

use nalgebra::{Matrix3, Vector3};
use telehand_glove::{Axis, GloveSource, ObjectSpec, Operator, OperatorProfile, Shape, TaskSpec};
use telehand_intent::{Binding, Calibration, ContactModel, EstimatorConfig, IntentEstimator, Routine, fit_matrix};

/// The synthetic operator performs the routine; its glove samples go
/// through the estimator with a known distortion `D` applied as its
/// "calibration" (so the estimator's output is `D θ_raw`); the fit of the
/// distorted output must come out as (fit of the raw output) · D⁻¹: it
/// recovers the scale the distortion introduced, whatever the estimator's
/// own error.
#[test]
fn the_routine_fit_recovers_a_known_synthetic_scale() {
    let routine = Routine::default();
    let binding = Binding::dexmo_to_allegro();
    let sign = binding.mirror_rotation(&Vector3::repeat(1.0));
    let fit_with = |d: Matrix3<f64>| {
        let mut pairs = Vec::new();
        for (a, axis) in Axis::ALL.into_iter().enumerate() {
            let prompts: Vec<(f64, f64)> = routine.block(a).iter().map(|p| (p.start_s, sign[a] * p.angle)).collect();
            let task = TaskSpec::new(axis).with_duration(routine.block_s());
            let profile = OperatorProfile::by_name("steady").unwrap();
            let mut op =
                Operator::scripted(profile, ObjectSpec::new(Shape::Cube, 0.06), task, 11 + a as u64, &prompts).unwrap();
            let mut est =
                IntentEstimator::dexmo_allegro(EstimatorConfig { contacts: ContactModel::Glove, ..Default::default() })
                    .unwrap();
            est.set_calibration(d);
            let mut estimates = Vec::new();
            while let Some(s) = op.next_sample().unwrap() {
                let e = est.step(&s).unwrap();
                estimates.push((s.header.stamp_ns as f64 * 1e-9, e.theta));
            }
            pairs.extend(routine.pairs(a, &estimates));
        }
        assert_eq!(pairs.len(), 12, "four holds per axis");
        fit_matrix(&pairs).unwrap()
    };
    let (raw, raw_rms) = fit_with(Matrix3::identity());
    let d = Matrix3::new(2.0, 0.0, 0.0, 0.0, 0.5, 0.1, 0.0, 0.0, 1.25);
    let (m, rms) = fit_with(d);
    let expected = raw * d.try_inverse().unwrap();
    assert!((m - expected).abs().max() < 1e-6 * expected.abs().max(), "{m} vs {expected}");
    assert!((rms - raw_rms).abs() < 1e-9);
    // The raw fit is close to the identity on the glove estimator's own
    // terms: it sees the operator's rotation, not the robot's.
    for k in 0..3 {
        assert!((0.5..2.0).contains(&raw[(k, k)]), "diagonal {k}: {raw}");
    }
}

fn sample() -> Calibration {
    let mut c = Calibration::identity("ada", "dexmo_glove_left", ContactModel::Glove);
    c.routine = "test".into();
    c.fit.matrix = [[1.2, 0.01, -0.02], [0.0, 0.9, 0.03], [0.05, 0.0, 1.4]];
    c.fit.holds = 12;
    c.fit.residual_rms_rad = 0.004;
    c
}

#[test]
fn a_calibration_file_round_trips() {
    let dir = std::env::temp_dir().join(format!("telehand-cal-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("ada.toml");
    let c = sample();
    c.write(&path).unwrap();
    let back = Calibration::from_file(&path).unwrap();
    assert_eq!(back, c);
    assert_eq!(back.matrix()[(2, 0)], 0.05);
    std::fs::remove_dir_all(&dir).ok();
}

fn error_of(text: &str) -> String {
    Calibration::from_toml_str(text, "users/ada.toml").unwrap_err().to_string()
}

#[test]
fn bad_files_name_the_file_and_the_key() {
    let good = sample().to_toml_string();
    let cases: Vec<(String, &str)> = vec![
        (good.replace("version = 1", "version = 7"), "version"),
        (good.replace("format = \"telehand-calibration\"", "format = \"other\""), "format"),
        (good.replace("format = \"telehand-calibration\"\n", ""), "format"),
        (good.replace("estimator = \"glove\"", "estimator = \"magic\""), "magic"),
        (good.replace("operator = \"ada\"\n", ""), "operator"),
        (good.replace("holds = 12", "holds = 12\ncolour = \"red\""), "colour"),
        (good.replace("[1.2, 0.01, -0.02]", "[0.0, 0.0, 0.0]"), "fit.matrix"),
        (good.replace("[1.2, 0.01, -0.02]", "[1.2, 0.01]"), "matrix"),
        (good.replace("residual_rms_rad = 0.004", "residual_rms_rad = -1.0"), "residual_rms_rad"),
        ("this is = not [toml".to_string(), "users/ada.toml"),
    ];
    for (text, key) in cases {
        let e = error_of(&text);
        assert!(e.starts_with("users/ada.toml: "), "names the file: {e}");
        assert!(e.contains(key), "names {key}: {e}");
    }
    let missing = Calibration::from_file("/nonexistent/ada.toml").unwrap_err().to_string();
    assert!(missing.contains("/nonexistent/ada.toml"), "{missing}");
}

#[test]
fn a_calibration_for_another_glove_or_estimator_is_refused() {
    let c = sample();
    let e = c.check_matches("manus_left", ContactModel::Glove, "ada.toml").unwrap_err().to_string();
    assert!(e.contains("ada.toml") && e.contains("glove") && e.contains("manus_left"), "{e}");
    let e = c.check_matches("dexmo_glove_left", ContactModel::Paper, "ada.toml").unwrap_err().to_string();
    assert!(e.contains("estimator"), "{e}");
    assert!(c.check_matches("dexmo_glove_left", ContactModel::Glove, "ada.toml").is_ok());
}
