//! The joint impedance loop.

use nalgebra::{DMatrix, Vector3};
use telehand_kinematics::{Data, Model, frames_forward_kinematics, rnea};

use crate::error::{ControllerError, Result, check_finite, check_len};
use crate::finger::Finger;
use crate::finger_chain::FingerChain;
use crate::impedance_config::ImpedanceConfig;

/// `τ = K(q_des − q) + D(q̇_des − q̇) + M q̈_des + C + g + Σ J_iᵀ f_i`
/// `+ c · (b · q̇_des + f_c · tanh(q̇_des / v_f))` (the joint friction of the
/// URDF's `<dynamics damping friction>`, fed forward:
/// [`ImpedanceConfig::friction_compensation`]),
/// clamped to the URDF effort limits.
///
/// The feed-forward `M(q_des) q̈_des + C(q_des, q̇_des) q̇_des + g(q_des)`
/// is one RNEA call at the desired state. The grasp term uses the
/// fingertip Jacobians at the measured `q`. Allocation-free after
/// [`Impedance::new`].
#[derive(Clone, Debug)]
pub struct Impedance {
    config: ImpedanceConfig,
    chains: Vec<FingerChain>,
    kp: Vec<f64>,
    kd: Vec<f64>,
    effort: Vec<f64>,
    /// `c · f_c` per joint (N·m).
    friction: Vec<f64>,
    /// `c · b` per joint (N·m·s/rad).
    viscous: Vec<f64>,
    data: Data,
    jbuf: DMatrix<f64>,
    tau: Vec<f64>,
    saturated: usize,
}

impl Impedance {
    /// A loop for the whole hand.
    pub fn new(model: &Model, config: ImpedanceConfig) -> Result<Self> {
        config.validate()?;
        let nv = model.nv;
        let mut kp = vec![config.stiffness[1]; nv];
        let mut kd = vec![config.damping[1]; nv];
        let mut chains = Vec::new();
        for f in Finger::ALL {
            let c = FingerChain::new(model, f)?;
            for k in 0..4 {
                kp[c.idx[k]] = config.stiffness[k];
                kd[c.idx[k]] = config.damping[k];
            }
            chains.push(c);
        }
        let effort = model.joints[1..].iter().map(|j| j.limits.effort * config.effort_fraction).collect();
        let c = config.friction_compensation;
        let friction = model.joints[1..].iter().map(|j| j.dynamics.friction * c).collect();
        let viscous = model.joints[1..].iter().map(|j| j.dynamics.damping * c).collect();
        Ok(Self {
            config,
            chains,
            kp,
            kd,
            effort,
            friction,
            viscous,
            data: Data::new(model),
            jbuf: DMatrix::zeros(6, 4),
            tau: vec![0.0; nv],
            saturated: 0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ImpedanceConfig {
        &self.config
    }

    /// The last torque command.
    pub fn torque(&self) -> &[f64] {
        &self.tau
    }

    /// How many joints the last step clamped at their effort limit.
    pub fn saturated_joints(&self) -> usize {
        self.saturated
    }

    /// The effort limits applied (N·m).
    pub fn effort_limits(&self) -> &[f64] {
        &self.effort
    }

    /// One step. `grasp_forces` are `(finger, force the fingertip applies
    /// to the object, world axes)`; pass an empty slice for none.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        model: &Model,
        q: &[f64],
        qd: &[f64],
        q_des: &[f64],
        qd_des: &[f64],
        qdd_des: &[f64],
        grasp_forces: &[(Finger, Vector3<f64>)],
    ) -> Result<&[f64]> {
        let nv = self.tau.len();
        for (what, x) in [("q", q), ("qd", qd), ("q_des", q_des), ("qd_des", qd_des), ("qdd_des", qdd_des)] {
            check_len(what, nv, x.len())?;
            check_finite(what, x)?;
        }
        if self.config.feed_forward {
            let ff = rnea(model, &mut self.data, q_des, qd_des, qdd_des)?;
            for i in 0..nv {
                self.tau[i] = ff[i];
            }
        } else {
            self.tau.iter_mut().for_each(|t| *t = 0.0);
        }
        for i in 0..nv {
            self.tau[i] += self.kp[i] * (q_des[i] - q[i]) + self.kd[i] * (qd_des[i] - qd[i]);
            self.tau[i] +=
                self.viscous[i] * qd_des[i] + self.friction[i] * (qd_des[i] / self.config.friction_velocity).tanh();
        }
        if !grasp_forces.is_empty() {
            frames_forward_kinematics(model, &mut self.data, q)?;
            for (finger, f) in grasp_forces {
                if !f.iter().all(|x| x.is_finite()) {
                    return Err(ControllerError::NonFinite { what: "grasp force" });
                }
                let Some(chain) = self.chains.iter().find(|c| c.finger == *finger) else { continue };
                let j = chain.tip_jacobian(model, &self.data, &mut self.jbuf)?;
                let t = j.transpose() * f;
                for k in 0..4 {
                    self.tau[chain.idx[k]] += t[k];
                }
            }
        }
        self.saturated = 0;
        for i in 0..nv {
            let lim = self.effort[i];
            let t = self.tau[i];
            let c = if t.is_finite() { t.clamp(-lim, lim) } else { 0.0 };
            if c != t {
                self.saturated += 1;
            }
            self.tau[i] = c;
        }
        Ok(&self.tau)
    }
}
