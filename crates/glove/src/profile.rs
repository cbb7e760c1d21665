//! How a synthetic operator moves.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The parameters of one synthetic operator's motion (see DESIGN.md, "The
/// operator model"). Angles in rad, times in s.
///
/// Each move goes from the current angle to a random target within
/// `±amplitude`, following a time-warped minimum-jerk profile
/// `s(τ) = mj(τ^onset)` (`mj(u) = 10u³ − 15u⁴ + 6u⁵`): with `onset > 1` the
/// start is slower than the end (slow start, surge, slow saturation, as the
/// paper reports). Its duration is `1.875·|Δ| / peak_speed` (the
/// minimum-jerk peak-speed relation), at least `min_move_s`. Between moves
/// the operator waits a uniform random time in `[pause_min_s, pause_max_s]`;
/// the first move starts after `reaction_s`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OperatorProfile {
    /// Name of the profile.
    pub name: String,
    /// Peak angular speed of a move (rad/s).
    pub peak_speed: f64,
    /// Largest |angle| of a target (rad).
    pub amplitude: f64,
    /// Smallest step between successive targets, as a fraction of
    /// `amplitude`.
    pub min_step: f64,
    /// Shortest move (s).
    pub min_move_s: f64,
    /// Shortest wait between moves (s).
    pub pause_min_s: f64,
    /// Longest wait between moves (s).
    pub pause_max_s: f64,
    /// Wait before the first move (s).
    pub reaction_s: f64,
    /// Onset asymmetry exponent (1 = symmetric minimum jerk).
    pub onset: f64,
    /// Physiological tremor amplitude on the object angle (rad).
    pub tremor_amp: f64,
    /// Tremor frequency (Hz), 8-12.
    pub tremor_hz: f64,
    /// Gaussian encoder noise (rad, standard deviation) before
    /// quantisation.
    pub noise_std: f64,
}

impl OperatorProfile {
    fn base(name: &str) -> Self {
        Self {
            name: name.to_string(),
            peak_speed: 1.0,
            amplitude: 0.35,
            min_step: 0.3,
            min_move_s: 0.4,
            pause_min_s: 0.4,
            pause_max_s: 1.2,
            reaction_s: 0.5,
            onset: 1.4,
            tremor_amp: 0.003,
            tremor_hz: 10.0,
            noise_std: 0.002,
        }
    }

    /// The named profiles: `steady`, `fast`, `hesitant`, `tremor`, `noisy`,
    /// `large-amplitude`, `small-amplitude`, `slow`.
    #[allow(clippy::vec_init_then_push)]
    pub fn named() -> Vec<OperatorProfile> {
        let mut v = Vec::new();
        v.push(Self::base("steady"));
        v.push(Self { peak_speed: 2.2, pause_min_s: 0.2, pause_max_s: 0.6, onset: 1.6, ..Self::base("fast") });
        v.push(Self {
            peak_speed: 0.7,
            pause_min_s: 1.0,
            pause_max_s: 2.5,
            reaction_s: 1.2,
            onset: 2.0,
            ..Self::base("hesitant")
        });
        v.push(Self { tremor_amp: 0.012, tremor_hz: 8.5, ..Self::base("tremor") });
        v.push(Self { noise_std: 0.006, tremor_hz: 11.0, ..Self::base("noisy") });
        v.push(Self { amplitude: 0.6, peak_speed: 1.4, tremor_hz: 9.0, ..Self::base("large-amplitude") });
        v.push(Self { amplitude: 0.18, peak_speed: 0.6, tremor_hz: 12.0, ..Self::base("small-amplitude") });
        v.push(Self { peak_speed: 0.45, min_move_s: 0.8, onset: 1.2, tremor_hz: 9.5, ..Self::base("slow") });
        v
    }

    /// A named profile.
    pub fn by_name(name: &str) -> Option<OperatorProfile> {
        Self::named().into_iter().find(|p| p.name == name)
    }

    /// A profile by name as configurations and command lines give it: a
    /// named one (`fast`), or a personalised one (`fast#77`:
    /// [`OperatorProfile::personalised`] with seed 77 and the dataset's
    /// spread, [`crate::DatasetSpec::spread`], so `hesitant#2034` is the
    /// dataset's operator of that seed). Any seed is allowed, which makes
    /// operators outside every dataset reproducible. The error says what is
    /// wrong and lists the named profiles.
    pub fn resolve(name: &str) -> Result<OperatorProfile, String> {
        let known = || Self::named().into_iter().map(|p| p.name).collect::<Vec<_>>().join(", ");
        let (base, seed) = match name.split_once('#') {
            Some((base, seed)) => {
                let seed = seed.parse::<u64>().map_err(|e| {
                    format!("operator {name:?}: the part after '#' must be a seed (an unsigned integer): {e}")
                })?;
                (base, Some(seed))
            }
            None => (name, None),
        };
        let profile = Self::by_name(base)
            .ok_or_else(|| format!("operator {name:?}: unknown profile {base:?}, expected one of {}", known()))?;
        Ok(match seed {
            Some(seed) => profile.personalised(seed, crate::DatasetSpec::default().spread),
            None => profile,
        })
    }

    /// The same profile with an individual's variation: speed, amplitude,
    /// pauses, onset and tremor scaled by up to ±`spread` (e.g. 0.15),
    /// deterministic in `seed`. The name gets a `#seed` suffix.
    pub fn personalised(&self, seed: u64, spread: f64) -> OperatorProfile {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_0f0b_e2a7_u64.rotate_left(7));
        let mut f = || 1.0 + spread * (2.0 * rng.random::<f64>() - 1.0);
        Self {
            name: format!("{}#{seed}", self.name),
            peak_speed: self.peak_speed * f(),
            amplitude: self.amplitude * f(),
            min_step: self.min_step,
            min_move_s: self.min_move_s,
            pause_min_s: self.pause_min_s * f(),
            pause_max_s: self.pause_max_s * f(),
            reaction_s: self.reaction_s * f(),
            onset: (self.onset * f()).max(1.0),
            tremor_amp: self.tremor_amp * f(),
            tremor_hz: (self.tremor_hz * f()).clamp(8.0, 12.0),
            noise_std: self.noise_std * f(),
        }
    }
}
