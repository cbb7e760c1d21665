//! Configuration of the resolved-rate loop.

use serde::{Deserialize, Serialize};

/// Gains and limits of the resolved-rate loop (the paper's Algorithm 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ResolvedRateConfig {
    /// Loop rate (Hz); the paper runs it at 20 Hz.
    pub rate_hz: f64,
    /// The paper's η: `q_des += η q̇ Δt` (1/s when the twist is the pose
    /// error).
    pub eta: f64,
    /// Also correct the object's position error (`v = o_goal − o`); the
    /// paper's rotation-only intent leaves the goal position at the start.
    pub track_position: bool,
    /// Largest object angular speed the loop asks for, `|ω_goal + η e|`
    /// (rad/s), before slip compensation scales it
    /// ([`ResolvedRateConfig::slip_speed_headroom`]); a sphere's is
    /// [`ResolvedRateConfig::sphere_max_angular_speed`].
    pub max_angular_speed: f64,
    /// Largest commanded object speed `η |v|` (m/s).
    pub max_linear_speed: f64,
    /// λ_max of the adaptive damping (m).
    pub lambda_max: f64,
    /// ε: damping starts when a finger's smallest singular value drops
    /// below it (m).
    pub singular_epsilon: f64,
    /// Fraction of each URDF velocity limit the command may use.
    pub velocity_fraction: f64,
    /// Margin kept inside the URDF position limits (rad).
    pub position_margin: f64,
    /// Add the goal's own angular velocity to the commanded object twist
    /// (`ω = ω_goal + η · log(Rᵀ R_o)`), so a moving goal is followed
    /// without the first-order lag `1/η`; the paper has none (false).
    pub feed_forward: bool,
    /// With [`ResolvedRateConfig::feed_forward`]: how far (rad) the object
    /// may lead its goal along the goal's rate before that rate is
    /// withheld. The fed-forward share falls from 1 (the object trails or
    /// is level) to 0 (it leads by this much), so a rate that goes on past
    /// the goal's stop (a predicted trajectory runs on, or the estimate's
    /// rate arrives late) does not carry the object further past it while
    /// the error feedback brings it back. 0: always fed forward.
    pub feed_forward_lead_rad: f64,
    /// Each finger's fourth joint is redundant for its tip's three
    /// directions: its null space pulls the joints toward the middle of
    /// their ranges at this rate (1/s; `q̇ += (I − J⁺J)·k·(q_mid − q_des)`),
    /// so no finger curls into a limit it then cannot leave. The paper has
    /// none (0).
    pub null_space_gain: f64,
    /// Move each finger's contact point with the object, not its fingertip
    /// sphere's centre: the finger-fixed point where the sphere touches
    /// the object's surface gets the object's velocity there,
    /// `(J_v − [c − p_tip]× J_ω) q̇ = v + ω × (c − p_o)`. That is the
    /// kinematics of fingertips that roll on the object (MuJoCo's contacts,
    /// which resist spin but not rolling; a real hand's hard fingertips).
    /// Moving the tip centres with the object (false, the paper's) treats
    /// them as glued to it, which over a rolling contact turns a ball
    /// further than asked.
    pub rolling_contacts: bool,
    /// Slip compensation (s; 0: off, the paper's). Soft fingertips slip and
    /// fingers yield under load, so the object turns by only a share `r` of
    /// the commanded rotation, and the error feedback closes the rest at
    /// `η`: a moving goal is trailed by `(1 − r)/(r η)`. With a time
    /// constant here, `r` is measured online per world axis (least squares
    /// of the object's measured rate on the command that produced it,
    /// forgetting over this many seconds) and the commanded twist is
    /// divided by it, within [0.5, 1.5].
    pub slip_compensation_s: f64,
    /// How much faster than [`ResolvedRateConfig::max_angular_speed`] the
    /// slip-compensated command may turn the fingers (≥ 1): the cap bounds
    /// the speed the object is to realise, and an object that realises a
    /// share `r` needs the fingers at `1/r` of it. 1: the cap bounds the
    /// command as sent, so an object that slips turns at no more than `r`
    /// times the cap. Applies to objects with a flat face or a straight
    /// side (cubes, cylinders); a sphere's is
    /// [`ResolvedRateConfig::sphere_slip_speed_headroom`].
    pub slip_speed_headroom: f64,
    /// [`ResolvedRateConfig::slip_speed_headroom`] for a sphere (≥ 1). A
    /// fingertip driven faster than a flat face turns slides on it; one
    /// driven faster than a ball turns rolls the ball about another axis,
    /// and on MuJoCo the extra speed bought a ball no lag and cost it grips
    /// (docs/fidelity-notes.md, stop 39).
    pub sphere_slip_speed_headroom: f64,
    /// [`ResolvedRateConfig::max_angular_speed`] for a sphere (rad/s; 0: the
    /// same). A ball is held by friction at the fingertips alone, with no
    /// face or side to push: turned fast, it rolls between them about
    /// another axis and out of the grasp, where a cube turned as fast
    /// follows (docs/fidelity-notes.md, stop 45).
    pub sphere_max_angular_speed: f64,
}

impl Default for ResolvedRateConfig {
    fn default() -> Self {
        Self {
            rate_hz: 20.0,
            eta: 4.0,
            track_position: true,
            max_angular_speed: 1.0,
            max_linear_speed: 0.05,
            lambda_max: 0.01,
            singular_epsilon: 0.01,
            velocity_fraction: 1.0,
            position_margin: 0.01,
            feed_forward: false,
            feed_forward_lead_rad: 0.0,
            null_space_gain: 0.0,
            rolling_contacts: false,
            slip_compensation_s: 0.0,
            slip_speed_headroom: 1.0,
            sphere_slip_speed_headroom: 1.0,
            sphere_max_angular_speed: 0.0,
        }
    }
}

impl ResolvedRateConfig {
    pub(crate) fn validate(&self) -> crate::Result<()> {
        let pos = |x: f64| x.is_finite() && x > 0.0;
        if !(pos(self.rate_hz)
            && pos(self.eta)
            && pos(self.max_angular_speed)
            && pos(self.max_linear_speed)
            && pos(self.lambda_max)
            && pos(self.singular_epsilon)
            && pos(self.velocity_fraction)
            && self.position_margin >= 0.0
            && self.feed_forward_lead_rad.is_finite()
            && self.feed_forward_lead_rad >= 0.0
            && self.null_space_gain.is_finite()
            && self.null_space_gain >= 0.0
            && self.slip_compensation_s.is_finite()
            && self.slip_compensation_s >= 0.0
            && self.slip_speed_headroom.is_finite()
            && self.slip_speed_headroom >= 1.0
            && self.sphere_slip_speed_headroom.is_finite()
            && self.sphere_slip_speed_headroom >= 1.0
            && self.sphere_max_angular_speed.is_finite()
            && self.sphere_max_angular_speed >= 0.0)
        {
            return Err(crate::ControllerError::InvalidConfig(format!("resolved-rate: {self:?}")));
        }
        Ok(())
    }
}
