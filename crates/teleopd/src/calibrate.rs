//! `teleopd calibrate`: the guided calibration routine
//! ([`telehand_intent::Routine`]) performed by the synthetic operator or by
//! a person wearing a live glove, and the calibration file it writes.

use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use nalgebra::Vector3;
use telehand_glove::{Axis, GloveSource, ObjectSpec, Operator, OperatorProfile, TaskSpec};
use telehand_intent::{
    Binding, CALIBRATION_FORMAT, CALIBRATION_VERSION, Calibration, CalibrationFit, IntentEstimator, Routine, fit_matrix,
};

use crate::config::Config;

/// The uncalibrated estimator the configuration describes.
fn estimator(config: &Config) -> Result<IntentEstimator> {
    IntentEstimator::dexmo_allegro(config.master.estimator_config()).context("intent estimator")
}

/// Fits the calibration from every block's `(prompted, mean estimate)`
/// pairs.
fn finish(
    config: &Config,
    est: &IntentEstimator,
    operator: &str,
    routine_text: String,
    pairs: &[(Vector3<f64>, Vector3<f64>)],
) -> Result<Calibration> {
    let (m, rms) = fit_matrix(pairs).context("calibration fit")?;
    Ok(Calibration {
        format: CALIBRATION_FORMAT.into(),
        version: CALIBRATION_VERSION,
        operator: operator.into(),
        glove: est.glove_name().into(),
        estimator: config.master.estimator,
        routine: routine_text,
        fit: CalibrationFit { matrix: m.into(), holds: pairs.len(), residual_rms_rad: rms },
    })
}

/// The synthetic operator `profile` performs the routine holding `object`.
/// Only the prompts and the glove's encoders are used; the operator's true
/// rotation is not read.
pub fn synthetic(
    config: &Config,
    profile: &OperatorProfile,
    object: ObjectSpec,
    seed: u64,
    routine: &Routine,
) -> Result<Calibration> {
    let binding = Binding::dexmo_to_allegro();
    // Prompts are hand-frame angles; the operator turns its own (left) hand,
    // mirrored.
    let sign = binding.mirror_rotation(&Vector3::repeat(1.0));
    let mut pairs = Vec::new();
    let mut est = estimator(config)?;
    for (a, axis) in Axis::ALL.into_iter().enumerate() {
        let prompts: Vec<(f64, f64)> = routine.block(a).iter().map(|p| (p.start_s, sign[a] * p.angle)).collect();
        let task = TaskSpec::new(axis).with_duration(routine.block_s()).with_rate(config.master.glove_rate_hz);
        let mut op = Operator::scripted(profile.clone(), object, task, seed.wrapping_add(a as u64), &prompts)?;
        est.reset();
        let mut estimates = Vec::new();
        while let Some(s) = op.next_sample()? {
            if let Ok(e) = est.step(&s) {
                estimates.push((s.header.stamp_ns as f64 * 1e-9, e.theta));
            }
        }
        pairs.extend(routine.pairs(a, &estimates));
    }
    let text = format!(
        "synthetic operator '{}' (seed {seed}), {} held, {} rad about x, y, z; move {} s, hold {} s",
        profile.name,
        object.name(),
        routine.amplitude,
        routine.move_s,
        routine.hold_s
    );
    finish(config, &est, &profile.name, text, &pairs)
}

/// A person performs the routine with the live glove `source`: each prompt
/// is printed with `say` when due; samples are read as they come for the
/// routine's length (`source` returns `None` while no sample is waiting).
pub fn live(
    config: &Config,
    operator: &str,
    source: &mut dyn GloveSource,
    routine: &Routine,
    mut say: impl FnMut(&str),
) -> Result<Calibration> {
    let mut pairs = Vec::new();
    let mut est = estimator(config)?;
    for (a, axis) in Axis::ALL.into_iter().enumerate() {
        say(&format!(
            "block {}: hold the reference object still in your grasp; rotations about {} follow",
            a + 1,
            axis.name()
        ));
        est.reset();
        let mut prompts = routine.block(a).into_iter().peekable();
        let start = Instant::now();
        let mut estimates = Vec::new();
        let mut received = 0usize;
        while start.elapsed().as_secs_f64() < routine.block_s() {
            let t = start.elapsed().as_secs_f64();
            if let Some(p) = prompts.peek()
                && t >= p.start_s
            {
                say(&format!(
                    "  turn to {:+.2} rad about {} within {:.1} s, then hold",
                    p.angle,
                    axis.name(),
                    p.move_s
                ));
                prompts.next();
            }
            match source.next_sample()? {
                Some(s) => {
                    received += 1;
                    if let Ok(e) = est.step(&s) {
                        estimates.push((t, e.theta));
                    }
                }
                None => std::thread::sleep(Duration::from_millis(2)),
            }
        }
        if received == 0 {
            bail!("no glove samples arrived during block {} (is the glove publishing?)", a + 1);
        }
        pairs.extend(routine.pairs(a, &estimates));
    }
    let text = format!(
        "live glove, {} rad about x, y, z; move {} s, hold {} s",
        routine.amplitude, routine.move_s, routine.hold_s
    );
    finish(config, &est, operator, text, &pairs)
}
