//! How much of the commanded object rotation the object actually makes,
//! measured online per axis, and the command scaled to make up the rest
//! ([`crate::ResolvedRateConfig::slip_compensation_s`]).

use nalgebra::{Matrix3, Vector3};
use telehand_kinematics::spatial::so3::log_so3;

/// The realised share is kept within these bounds: a command is at most
/// doubled, and cut to no less than two thirds.
const MIN_REALISED: f64 = 0.5;
const MAX_REALISED: f64 = 1.5;

/// An axis's share is estimated only once its commanded rate, averaged over
/// the forgetting window, is at least this (rad/s): a still goal says
/// nothing about slip, and the estimate is kept from the last motion.
const MIN_COMMANDED_RATE: f64 = 0.05;

/// ... and at least this share of the most-commanded axis's mean square.
const MIN_SHARE_OF_MAIN: f64 = 0.25;

/// Online least squares, per axis `a` of the world (palm) frame, of the
/// object's measured angular velocity on the command that produced it:
/// `ω_meas,a ≈ r_a · ω_cmd,a`, with exponential forgetting over `tau` s.
///
/// Soft contacts slip and fingers yield under load, so a hand turns its
/// object by only a share `r_a` of what the resolved rate asks (MuJoCo's
/// hand: about half about the palm normal for a cube). The position
/// feedback `η · error` then closes the rest only at `η`, so a ramp
/// trails its goal by `(1 − r)/(r η)`. Dividing the command by the
/// measured `r_a` restores the feedforward's reach; a share that has not
/// been measured yet is 1 (no change). The object's rate is the finite
/// difference of the measured poses between two steps, the command the one
/// the earlier step sent.
#[derive(Clone, Debug)]
pub(crate) struct SlipCompensation {
    tau: f64,
    previous: Option<(Matrix3<f64>, Vector3<f64>)>,
    sxy: Vector3<f64>,
    sxx: Vector3<f64>,
    realised: Vector3<f64>,
}

impl SlipCompensation {
    /// An estimate forgetting over `tau` s (0: off, every share 1).
    pub(crate) fn new(tau: f64) -> Self {
        Self { tau, previous: None, sxy: Vector3::zeros(), sxx: Vector3::zeros(), realised: Vector3::repeat(1.0) }
    }

    /// The realised share per axis (1 where not measured, or off).
    pub(crate) fn realised(&self) -> Vector3<f64> {
        self.realised
    }

    /// Updates the estimate with the object's rotation `r` now (world),
    /// `dt` after the step that sent the last command ([`Self::sent`]; off,
    /// none is recorded and nothing is measured).
    pub(crate) fn update(&mut self, r: &Matrix3<f64>, dt: f64) {
        let Some((r0, sent)) = self.previous.take() else { return };
        let measured = log_so3(&(r * r0.transpose())) / dt;
        let keep = (-dt / self.tau).exp();
        // The forgetting window holds about tau/dt steps.
        let excitation = MIN_COMMANDED_RATE.powi(2) * self.tau / dt;
        for a in 0..3 {
            self.sxy[a] = keep * self.sxy[a] + sent[a] * measured[a];
            self.sxx[a] = keep * self.sxx[a] + sent[a] * sent[a];
        }
        // An axis commanded far less than the main one carries the
        // corrections of the grasp's leakage: its measured rate is the main
        // motion's coupling and noise, not its own response.
        let main = self.sxx.max();
        for a in 0..3 {
            if self.sxx[a] >= excitation && self.sxx[a] >= MIN_SHARE_OF_MAIN * main {
                self.realised[a] = (self.sxy[a] / self.sxx[a]).clamp(MIN_REALISED, MAX_REALISED);
            }
        }
    }

    /// The command `w` (rad/s, world) scaled by the inverse shares.
    pub(crate) fn compensate(&self, w: &Vector3<f64>) -> Vector3<f64> {
        w.component_div(&self.realised)
    }

    /// Records the command this step sent (after every limit), with the
    /// object's rotation `r` it started from.
    pub(crate) fn sent(&mut self, r: &Matrix3<f64>, w: &Vector3<f64>) {
        if self.tau > 0.0 {
            self.previous = Some((*r, *w));
        }
    }

    /// No command in force (a hold): the next step has no previous command
    /// to measure against. The shares are kept.
    pub(crate) fn pause(&mut self) {
        self.previous = None;
    }

    /// Forgets the shares too (a new grasp).
    pub(crate) fn reset(&mut self) {
        *self = Self::new(self.tau);
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;
    use telehand_kinematics::spatial::so3::exp_so3;

    use super::*;

    /// An object that turns by a known share of each axis's command (0.6,
    /// 1.0, 1.3) under a command that moves every axis is measured at those
    /// shares (least squares of a noiseless linear response is exact), and
    /// the next command is divided by them.
    #[test]
    fn measures_a_known_share_per_axis() {
        let share = Vector3::new(0.6, 1.0, 1.3);
        let mut s = SlipCompensation::new(0.5);
        let mut r = Matrix3::identity();
        let dt = 0.01;
        for k in 0..300 {
            let t = k as f64 * dt;
            s.update(&r, dt);
            let w = s.compensate(&Vector3::new(0.4 * (3.0 * t).sin(), 0.3 * (2.0 * t).cos(), -0.5));
            s.sent(&r, &w);
            r = exp_so3(&(w.component_mul(&share) * dt)) * r;
        }
        assert!((s.realised() - share).norm() < 1e-6, "{:?}", s.realised());
        let w = Vector3::new(0.6, 0.5, 1.3);
        assert!((s.compensate(&w) - Vector3::new(1.0, 0.5, 1.0)).norm() < 1e-6);
    }

    /// Axes commanded too little to measure keep a share of 1: one far
    /// below the main axis (its corrections of the grasp's leakage), and
    /// every axis of a still goal. A share outside the bounds is clamped.
    #[test]
    fn unexcited_axes_keep_their_share_and_shares_are_bounded() {
        let mut s = SlipCompensation::new(0.5);
        let mut r = Matrix3::identity();
        let dt = 0.01;
        for _ in 0..300 {
            s.update(&r, dt);
            let w = Vector3::new(0.8, 0.02, 0.1);
            s.sent(&r, &w);
            // The object turns a fifth as far about x, three times as far
            // about z, and about y with no relation to its command.
            r = exp_so3(&(Vector3::new(0.16, -0.3, 0.3) * dt)) * r;
        }
        let got = s.realised();
        assert_eq!(got[0], MIN_REALISED, "{got:?}");
        assert_eq!(got[1], 1.0, "{got:?}");
        assert_eq!(got[2], 1.0, "{got:?}");
        // Off: every command passes unchanged.
        let mut off = SlipCompensation::new(0.0);
        off.update(&r, dt);
        off.sent(&r, &Vector3::new(1.0, 1.0, 1.0));
        off.update(&Matrix3::identity(), dt);
        assert_eq!(off.compensate(&Vector3::new(0.3, -0.2, 0.1)), Vector3::new(0.3, -0.2, 0.1));
    }
}
