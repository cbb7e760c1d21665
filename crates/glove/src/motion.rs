//! Models of how a person turns a held object: the angle about the task's
//! axis over time, before tremor, inverse kinematics and encoder noise.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::OperatorProfile;

/// Which model of human motion drives a synthetic operator. Every family
/// is scaled by the operator's [`OperatorProfile`] (amplitude, peak speed,
/// onset, pauses) and gets the same physiological tremor, glove fit and
/// encoder noise; they differ in the shape of the motion itself.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MotionModel {
    /// Point-to-point moves, each a time-warped minimum-jerk profile
    /// (bell-shaped speed, zero velocity at both ends), separated by waits:
    /// the profile's own model (see [`OperatorProfile`]).
    #[default]
    MoveAndWait,
    /// Continuous exploratory turning without waits: a sum of five
    /// sinusoids with random phases, frequencies log-uniform over a band set
    /// by the profile (0.3-1.5 times `peak_speed / (2π amplitude)` Hz, the
    /// frequency at which a sine of the profile's amplitude has its peak
    /// speed) and amplitudes falling as 1/f,
    /// scaled so the largest |angle| over the task is the profile's
    /// amplitude.
    Sines,
    /// Minimum-jerk motion through via-points (Flash and Hogan's via-point
    /// model): random targets within ±amplitude joined by quintic segments
    /// that pass through each via-point with a velocity (the slope between
    /// its neighbours, zero where the path turns back) and zero
    /// acceleration, so the hand slows at a via-point without stopping;
    /// steps of 0.2-0.6 amplitude go on in the same direction four times in
    /// five unless the amplitude runs out, so about half the via-points are
    /// passed with speed; one in ten is a short dwell.
    ViaPoints,
}

impl MotionModel {
    /// Every family, in a fixed order.
    pub const ALL: [MotionModel; 3] = [MotionModel::MoveAndWait, MotionModel::Sines, MotionModel::ViaPoints];

    /// The family's name (kebab case, as in the dataset's metadata).
    pub fn name(self) -> &'static str {
        match self {
            MotionModel::MoveAndWait => "move-and-wait",
            MotionModel::Sines => "sines",
            MotionModel::ViaPoints => "via-points",
        }
    }

    /// The family called `name`.
    pub fn by_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// A planned angle trajectory of the [`MotionModel::Sines`] or
/// [`MotionModel::ViaPoints`] family.
#[derive(Clone, Debug)]
pub(crate) enum Trajectory {
    /// `Σ a_i sin(2π f_i t + φ_i) − Σ a_i sin(φ_i)` (starts at 0).
    Sines { parts: Vec<(f64, f64, f64)>, offset: f64, start: f64 },
    /// Knots (t, angle, velocity); quintic Hermite between knots, zero
    /// acceleration at each.
    ViaPoints { knots: Vec<(f64, f64, f64)> },
}

impl Trajectory {
    /// The trajectory of `model` for an operator with profile `p` over
    /// `duration_s`; `None` for [`MotionModel::MoveAndWait`] (the operator's own plan).
    pub(crate) fn plan(model: MotionModel, p: &OperatorProfile, duration_s: f64, rng: &mut ChaCha8Rng) -> Option<Self> {
        match model {
            MotionModel::MoveAndWait => None,
            MotionModel::Sines => Some(sines(p, duration_s, rng)),
            MotionModel::ViaPoints => Some(via_points(p, duration_s, rng)),
        }
    }

    /// The angle (rad) at `t` (s from the task start).
    pub(crate) fn angle(&self, t: f64) -> f64 {
        match self {
            Trajectory::Sines { parts, offset, start } => {
                if t <= *start {
                    return 0.0;
                }
                let tt = t - start;
                // A half-second fade-in, so the motion starts at rest.
                let fade = ((tt / 0.5).min(1.0) * std::f64::consts::FRAC_PI_2).sin().powi(2);
                let s: f64 = parts.iter().map(|&(a, f, ph)| a * (std::f64::consts::TAU * f * tt + ph).sin()).sum();
                fade * (s - offset)
            }
            Trajectory::ViaPoints { knots } => {
                let Some(first) = knots.first() else { return 0.0 };
                if t <= first.0 {
                    return first.1;
                }
                let i = knots.partition_point(|k| k.0 <= t);
                if i >= knots.len() {
                    return knots[knots.len() - 1].1;
                }
                let (t0, x0, v0) = knots[i - 1];
                let (t1, x1, v1) = knots[i];
                quintic_hermite(t0, x0, v0, t1, x1, v1, t)
            }
        }
    }
}

fn sines(p: &OperatorProfile, duration_s: f64, rng: &mut ChaCha8Rng) -> Trajectory {
    let f_top = p.peak_speed / (std::f64::consts::TAU * p.amplitude);
    let (lo, hi) = ((0.3 * f_top).ln(), (1.5 * f_top).ln());
    let mut parts: Vec<(f64, f64, f64)> = (0..5)
        .map(|_| {
            let f = (lo + (hi - lo) * rng.random::<f64>()).exp();
            let ph = rng.random::<f64>() * std::f64::consts::TAU;
            (1.0 / f, f, ph)
        })
        .collect();
    let offset0: f64 = parts.iter().map(|&(a, _, ph)| a * ph.sin()).sum();
    // Scale so the largest |angle| over the task is the amplitude.
    let span = (duration_s - p.reaction_s).max(0.1);
    let peak = (0..=2000)
        .map(|k| {
            let t = span * k as f64 / 2000.0;
            (parts.iter().map(|&(a, f, ph)| a * (std::f64::consts::TAU * f * t + ph).sin()).sum::<f64>() - offset0)
                .abs()
        })
        .fold(1e-12, f64::max);
    let g = p.amplitude / peak;
    parts.iter_mut().for_each(|x| x.0 *= g);
    Trajectory::Sines { parts, offset: offset0 * g, start: p.reaction_s }
}

fn via_points(p: &OperatorProfile, duration_s: f64, rng: &mut ChaCha8Rng) -> Trajectory {
    // Via-points: (time, angle); segment durations from the minimum-jerk
    // peak-speed relation, as the operator's own moves, but without waits.
    let mut pts = vec![(p.reaction_s, 0.0f64)];
    let mut dwell = vec![false];
    let (mut t, mut a, mut dir) = (p.reaction_s, 0.0f64, if rng.random::<f64>() < 0.5 { 1.0 } else { -1.0 });
    while t < duration_s + 1.0 {
        // Mostly on in the same direction (a via-point passed with speed),
        // back where the amplitude runs out, or one time in five.
        if a * dir > 0.7 * p.amplitude || rng.random::<f64>() < 0.2 {
            dir = -dir;
        }
        let step = p.amplitude * (0.2 + 0.4 * rng.random::<f64>());
        let to = (a + dir * step).clamp(-p.amplitude, p.amplitude);
        let dur = (1.875 * (to - a).abs() / p.peak_speed).max(p.min_move_s) * (0.8 + 0.4 * rng.random::<f64>());
        t += dur;
        a = to;
        pts.push((t, a));
        let d = rng.random::<f64>() < 0.1;
        dwell.push(d);
        if d {
            t += p.pause_min_s * rng.random::<f64>();
            pts.push((t, a));
            dwell.push(true);
        }
    }
    let n = pts.len();
    let knots = (0..n)
        .map(|i| {
            let (ti, xi) = pts[i];
            let v = if i == 0 || i + 1 == n || dwell[i] {
                0.0
            } else {
                let (tp, xp) = pts[i - 1];
                let (tn, xn) = pts[i + 1];
                // Through the via-point at the slope between its neighbours,
                // at rest where the path turns back.
                if (xi - xp) * (xn - xi) <= 0.0 { 0.0 } else { (xn - xp) / (tn - tp) }
            };
            (ti, xi, v)
        })
        .collect();
    Trajectory::ViaPoints { knots }
}

/// The quintic with position and velocity given at both ends and zero
/// acceleration there (the minimum-jerk segment between two via-points).
fn quintic_hermite(t0: f64, x0: f64, v0: f64, t1: f64, x1: f64, v1: f64, t: f64) -> f64 {
    let h = t1 - t0;
    if h <= 0.0 {
        return x1;
    }
    let s = ((t - t0) / h).clamp(0.0, 1.0);
    let (s2, s3) = (s * s, s * s * s);
    let (s4, s5) = (s3 * s, s3 * s2);
    let h00 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5;
    let h10 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5;
    let h01 = 10.0 * s3 - 15.0 * s4 + 6.0 * s5;
    let h11 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5;
    h00 * x0 + h10 * h * v0 + h01 * x1 + h11 * h * v1
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::*;

    fn steady() -> OperatorProfile {
        OperatorProfile::by_name("steady").unwrap()
    }

    /// The quintic segment meets its end conditions (finite differences).
    #[test]
    fn quintic_hermite_meets_positions_and_velocities() {
        let (t0, x0, v0, t1, x1, v1) = (0.3, 0.1, 0.4, 1.1, -0.2, -0.3);
        let f = |t| quintic_hermite(t0, x0, v0, t1, x1, v1, t);
        let e = 1e-6;
        assert!((f(t0) - x0).abs() < 1e-12 && (f(t1) - x1).abs() < 1e-12);
        assert!(((f(t0 + e) - f(t0)) / e - v0).abs() < 1e-4);
        assert!(((f(t1) - f(t1 - e)) / e - v1).abs() < 1e-4);
        // zero acceleration at the knots
        let acc = |t: f64| (f(t + e) - 2.0 * f(t) + f(t - e)) / (e * e);
        assert!(acc(t0 + 2.0 * e).abs() < 0.05 && acc(t1 - 2.0 * e).abs() < 0.05);
    }

    /// Each family stays within the profile's amplitude, starts at rest at
    /// 0, and moves (not a constant).
    #[test]
    fn families_stay_within_the_amplitude_and_move() {
        let p = steady();
        for model in [MotionModel::Sines, MotionModel::ViaPoints] {
            let mut rng = ChaCha8Rng::seed_from_u64(3);
            let tr = Trajectory::plan(model, &p, 16.0, &mut rng).unwrap();
            let xs: Vec<f64> = (0..1600).map(|k| tr.angle(k as f64 / 100.0)).collect();
            let peak = xs.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            assert!(peak <= p.amplitude * 1.0001 && peak > 0.3 * p.amplitude, "{model:?}: peak {peak}");
            assert_eq!(xs[0], 0.0, "{model:?}");
            let speed = xs.windows(2).map(|w| (w[1] - w[0]).abs() * 100.0).fold(0.0f64, f64::max);
            assert!(speed > 0.1 * p.peak_speed && speed < 3.0 * p.peak_speed, "{model:?}: speed {speed}");
        }
    }

    /// Via-point motion passes many via-points without stopping (what sets
    /// it apart from move-and-wait): more than 40 % of the knots have speed.
    #[test]
    fn via_points_pass_through_with_speed() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let Trajectory::ViaPoints { knots } =
            Trajectory::plan(MotionModel::ViaPoints, &steady(), 60.0, &mut rng).unwrap()
        else {
            unreachable!()
        };
        let moving = knots.iter().filter(|k| k.2 != 0.0).count();
        assert!(moving * 5 > knots.len() * 2, "{moving} of {} knots passed with speed", knots.len());
    }

    #[test]
    fn names_round_trip() {
        for m in MotionModel::ALL {
            assert_eq!(MotionModel::by_name(m.name()), Some(m));
            assert_eq!(serde_json::to_string(&m).unwrap(), format!("\"{}\"", m.name()));
        }
    }
}
