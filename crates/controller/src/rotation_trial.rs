//! A closed-loop experiment: rotate the held object to a goal on the plant.

use nalgebra::Vector3;
use telehand_kinematics::Model;
use telehand_kinematics::spatial::{Se3, so3::exp_so3, so3::log_so3};

use crate::controller_config::ControllerConfig;
use crate::error::Result;
use crate::grasp::Grasp;
use crate::hand_controller::HandController;
use crate::hand_plant::HandPlant;
use crate::plant_config::PlantConfig;

/// One closed-loop run: controller and plant from the reference grasp, the
/// goal the reference pose turned by `angle` about a palm-frame `axis`
/// (about the object centre), sent as a fresh goal every controller tick.
#[derive(Clone, Debug)]
pub struct RotationTrial {
    /// Unit axis in palm-frame axes.
    pub axis: Vector3<f64>,
    /// Angle (rad).
    pub angle: f64,
    /// Duration (s).
    pub duration: f64,
    /// Plant step (s); the plant substeps inside.
    pub plant_dt: f64,
    /// Error tolerance for the settling time (rad).
    pub tolerance: f64,
    /// Controller configuration.
    pub controller: ControllerConfig,
    /// Plant configuration.
    pub plant: PlantConfig,
    /// Keep one sample every this many plant steps in the trace.
    pub trace_every: usize,
}

/// What a [`RotationTrial`] measured (on the plant's object pose).
#[derive(Clone, Debug, Default)]
pub struct RotationResult {
    /// `(t, orientation error angle)` samples (s, rad).
    pub trace: Vec<(f64, f64)>,
    /// Orientation error at the end (rad).
    pub final_error: f64,
    /// Object centre displacement from the start at the end (m).
    pub final_position_error: f64,
    /// Time after which the error stays within the tolerance (s), if it does.
    pub settling_time: Option<f64>,
    /// Largest `|τ_j| / τ_max,j` over the run.
    pub peak_torque_ratio: f64,
    /// Smallest normal force a fingertip pressed the object with in the
    /// plant after the first 0.25 s (N; negative would mean pulling).
    pub min_normal_force: f64,
    /// Largest `|f_t| / (μ f_n)` at a contact in the plant after the first
    /// 0.25 s (> 1: the
    /// sticking assumption would break; the real object would slip).
    pub max_friction_ratio: f64,
    /// Resolved-rate steps whose command a joint limit cut.
    pub limited_steps: usize,
    /// The last joint whose position limit stopped the motion.
    pub limiting_joint: Option<String>,
    /// Grasp-force solves that were not solved.
    pub failed_solves: usize,
    /// Whether q ever left the joint limits (never expected).
    pub limits_violated: bool,
    /// Overshoot: how far past the goal the object turned along the step,
    /// as a fraction of the step (0 when it never passed the goal).
    pub overshoot: f64,
}

impl RotationTrial {
    /// A trial with the default configurations: 20 Hz / 333 Hz / 1 kHz
    /// plant, 3 s, tolerance 0.02 rad.
    pub fn new(axis: Vector3<f64>, angle: f64) -> Self {
        Self {
            axis: axis.normalize(),
            angle,
            duration: 3.0,
            plant_dt: 1e-3,
            tolerance: 0.02,
            controller: ControllerConfig::default(),
            plant: PlantConfig::default(),
            trace_every: 10,
        }
    }

    /// Runs it.
    pub fn run(&self, model: &Model, grasp: &Grasp) -> Result<RotationResult> {
        let mut plant = HandPlant::with_grasp(model.clone(), grasp, self.plant.clone())?;
        let mut ctrl = HandController::new(model.clone(), grasp.clone(), self.controller.clone())?;
        let start = plant.object_pose().unwrap_or(grasp.reference_pose);
        let goal = Se3::new(exp_so3(&(self.axis * self.angle)) * start.rotation, start.translation);
        let lower = model.lower_limits();
        let upper = model.upper_limits();
        let effort: Vec<f64> = model.joints[1..].iter().map(|j| j.limits.effort).collect();
        let mu = grasp.object.friction;
        let mut r = RotationResult { min_normal_force: f64::INFINITY, ..Default::default() };
        let steps = (self.duration / self.plant_dt).round() as usize;
        let mut last_out = 0.0;
        let mut rr_count = 0usize;
        for n in 0..steps {
            let t = n as f64 * self.plant_dt;
            let pose = plant.object_pose().unwrap_or(start);
            ctrl.set_goal(&goal, t);
            let before = ctrl.resolved_rate_output().q_des.clone();
            let tau = ctrl.step(t, plant.q(), plant.v(), &pose)?.to_vec();
            if ctrl.resolved_rate_output().q_des != before || n == 0 {
                rr_count += 1;
                if ctrl.resolved_rate_output().limited {
                    r.limited_steps += 1;
                    if let Some(j) = ctrl.resolved_rate_output().limiting_joint {
                        r.limiting_joint = Some(model.joints[j + 1].name.clone());
                    }
                }
                if !ctrl.grasp_forces().status.is_ok() {
                    r.failed_solves += 1;
                }
            }
            for (t_j, e_j) in tau.iter().zip(&effort) {
                r.peak_torque_ratio = r.peak_torque_ratio.max(t_j.abs() / e_j);
            }
            plant.step(&tau, self.plant_dt)?;
            for i in 0..model.nv {
                if plant.q()[i] < lower[i] - 1e-12 || plant.q()[i] > upper[i] + 1e-12 {
                    r.limits_violated = true;
                }
            }
            let pose = plant.object_pose().unwrap_or(start);
            for (f, c) in plant.contact_forces().iter().zip(&grasp.contacts) {
                // The object pushes the finger with f; the finger pushes back with −f.
                let n_out = pose.rotation * c.normal;
                let fn_ = f.dot(&n_out);
                let ft = (f - n_out * fn_).norm();
                if t < 0.25 {
                    continue; // the initial squeeze transient
                }
                r.min_normal_force = r.min_normal_force.min(fn_);
                if fn_ > 1e-9 {
                    r.max_friction_ratio = r.max_friction_ratio.max(ft / (mu * fn_));
                }
            }
            let err = log_so3(&(pose.rotation.transpose() * goal.rotation)).norm();
            let progress = log_so3(&(start.rotation.transpose() * pose.rotation)).dot(&self.axis) / self.angle;
            r.overshoot = r.overshoot.max(progress - 1.0);
            if err > self.tolerance {
                last_out = t + self.plant_dt;
            }
            if n % self.trace_every.max(1) == 0 {
                r.trace.push((t + self.plant_dt, err));
            }
            r.final_error = err;
            r.final_position_error = (pose.translation - start.translation).norm();
        }
        let _ = rr_count;
        r.settling_time = if r.final_error <= self.tolerance { Some(last_out) } else { None };
        Ok(r)
    }
}
