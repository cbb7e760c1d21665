//! The synthetic operator: a virtual person holding a virtual object in the
//! glove.

use nalgebra::{DMatrix, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use telehand_kinematics::linalg::DampedLeastSquares;
use telehand_kinematics::spatial::exp_so3;
use telehand_kinematics::{Data, FrameId, Model, ReferenceFrame, frame_chain_jacobian, frames_forward_kinematics};
use telehand_msgs::{GLOVE_ENCODERS, GloveSample, Header};

use crate::motion::Trajectory;
use crate::{GloveError, GloveSource, MotionModel, ObjectSpec, OperatorProfile, Result, TaskSpec};

/// The glove model (`urdf/dexmo_glove_left.urdf`), embedded.
pub const GLOVE_URDF: &str = include_str!("../../../urdf/dexmo_glove_left.urdf");

/// The glove's fingertip frames, one per chain: index, middle, ring,
/// little, thumb.
pub const GLOVE_TIPS: [&str; 5] = ["index_tip", "middle_tip", "ring_tip", "little_tip", "thumb_tip"];

/// Encoder resolution: 12 bits over each joint's range.
pub const ENCODER_BITS: u32 = 12;

/// The glove configuration the operator starts from before fitting the
/// object: fingers curled 0.7 rad at the MCP, splits 0, thumb abducted
/// 0.6, flexed 0.35, MCP 0.3 (glove URDF order).
pub const GLOVE_REFERENCE: [f64; GLOVE_ENCODERS] = [0.0, 0.7, 0.0, 0.7, 0.0, 0.7, 0.0, 0.7, 0.6, 0.35, 0.3];

/// IK iterations per sample (warm-started from the previous sample).
const IK_ITERATIONS: usize = 3;
/// IK iterations to fit the initial grasp.
const IK_SETTLE: usize = 60;
/// DLS damping (m): small against fingertip Jacobian entries of about 0.05.
const IK_LAMBDA: f64 = 0.01;
/// Largest DLS damping (m) of a chain whose iterations stopped reducing
/// its error.
const IK_MAX_LAMBDA: f64 = 1.0;
/// Largest joint step of one IK iteration (rad).
const IK_MAX_STEP: f64 = 0.05;

#[derive(Clone, Copy, Debug)]
struct Move {
    start: f64,
    end: f64,
    from: f64,
    to: f64,
}

/// A virtual operator wearing the glove (see DESIGN.md, "The operator
/// model"): it holds an [`ObjectSpec`] with the five fingertips on the
/// object's surface and rotates it about the task's axis with the
/// [`OperatorProfile`]'s move-and-wait motion. Each sample's encoders come
/// from an inverse-kinematics fit of the glove model
/// (`urdf/dexmo_glove_left.urdf`) to the rotated contact points (a few
/// damped-least-squares iterations per chain, warm-started, the damping
/// raised where an iteration did not reduce the error, bounded by the
/// joint limits: a joint the fit would push past its stop rests on it and
/// the rest of the chain fits; with two joints per finger this is a
/// least-squares fit, so the glove sees a projection of the motion, as a
/// real glove does). The contacts are the fingertips after the initial fit
/// (where a finger cannot reach the object's surface, it touches the
/// object where it stops), so the object's rotation moves points the glove
/// measures,
/// plus Gaussian noise and 12-bit quantisation over each joint's range.
/// The true rotation vector rides along as ground truth.
///
/// Deterministic bit for bit in the seed.
///
/// ```
/// use telehand_glove::{Axis, GloveSource, ObjectSpec, Operator, OperatorProfile, Shape, TaskSpec};
///
/// let profile = OperatorProfile::by_name("steady").unwrap();
/// let task = TaskSpec::new(Axis::Y).with_duration(1.0);
/// let mut op = Operator::new(profile, ObjectSpec::new(Shape::Sphere, 0.06), task, 7)?;
/// let s = op.next_sample()?.unwrap();
/// assert_eq!(s.has_truth, 1);
/// # Ok::<(), telehand_glove::GloveError>(())
/// ```
#[derive(Clone, Debug)]
pub struct Operator {
    profile: OperatorProfile,
    object: ObjectSpec,
    task: TaskSpec,
    model: Model,
    data: Data,
    tips: [FrameId; 5],
    chains: Vec<Vec<usize>>,
    jac: Vec<DMatrix<f64>>,
    dls: Vec<DampedLeastSquares>,
    dq: Vec<f64>,
    /// Each chain's damping (Levenberg-Marquardt: raised where an
    /// iteration did not reduce the chain's error, lowered toward
    /// [`IK_LAMBDA`] where it did).
    lambda: [f64; 5],
    q: [f64; GLOVE_ENCODERS],
    lower: [f64; GLOVE_ENCODERS],
    upper: [f64; GLOVE_ENCODERS],
    centre: Vector3<f64>,
    contacts: [Vector3<f64>; 5],
    axis: Vector3<f64>,
    moves: Vec<Move>,
    move_idx: usize,
    /// The planned angle of a [`MotionModel`] other than move-and-wait.
    trajectory: Option<Trajectory>,
    tremor_phase: f64,
    tremor_mod_phase: f64,
    rng: ChaCha8Rng,
    k: usize,
    n: usize,
}

impl Operator {
    /// An operator with a profile, an object and a task, seeded.
    pub fn new(profile: OperatorProfile, object: ObjectSpec, task: TaskSpec, seed: u64) -> Result<Self> {
        check(&profile, &object, &task)?;
        let model = Model::from_urdf_str(GLOVE_URDF)?;
        let mut data = Data::new(&model);
        let mut tips = [0; 5];
        let mut chains = Vec::new();
        let mut jac = Vec::new();
        let mut dls = Vec::new();
        for (c, name) in GLOVE_TIPS.iter().enumerate() {
            tips[c] = model.frame_id(name)?;
            let idx = model.chain_indices(tips[c]);
            jac.push(DMatrix::zeros(6, idx.len()));
            dls.push(DampedLeastSquares::new(3, idx.len()));
            chains.push(idx);
        }
        let mut lower = [0.0; GLOVE_ENCODERS];
        let mut upper = [0.0; GLOVE_ENCODERS];
        lower.copy_from_slice(&model.lower_limits());
        upper.copy_from_slice(&model.upper_limits());

        // Object centre: halfway between the finger tips' centroid and the
        // thumb tip at the reference configuration.
        frames_forward_kinematics(&model, &mut data, &GLOVE_REFERENCE)?;
        let p: Vec<Vector3<f64>> = tips.iter().map(|&f| data.omf[f].translation).collect();
        let fingers = (p[0] + p[1] + p[2] + p[3]) / 4.0;
        let centre = 0.5 * (fingers + p[4]);
        let mut contacts = [Vector3::zeros(); 5];
        for c in 0..5 {
            contacts[c] = object.project_to_surface(&(p[c] - centre));
        }

        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let moves = plan(&profile, &task, &mut rng);
        let tremor_phase = rng.random::<f64>() * std::f64::consts::TAU;
        let tremor_mod_phase = rng.random::<f64>() * std::f64::consts::TAU;
        let mut axis = Vector3::zeros();
        axis[task.axis.index()] = 1.0;
        let n = task.samples();
        let mut op = Self {
            profile,
            object,
            task,
            model,
            data,
            tips,
            chains,
            jac,
            dls,
            dq: vec![0.0; 3],
            lambda: [IK_LAMBDA; 5],
            q: GLOVE_REFERENCE,
            lower,
            upper,
            centre,
            contacts,
            axis,
            moves,
            move_idx: 0,
            trajectory: None,
            tremor_phase,
            tremor_mod_phase,
            rng,
            k: 0,
            n,
        };
        op.solve(0.0, IK_SETTLE)?;
        // The grasp is where the fingertips are: a finger that cannot
        // reach its surface point (a joint at its limit) touches the
        // object where it stops, so the held object's contacts are the
        // settled fingertips and its rotation is a rigid motion of points
        // the glove does measure.
        frames_forward_kinematics(&op.model, &mut op.data, &op.q)?;
        for c in 0..5 {
            op.contacts[c] = op.data.omf[op.tips[c]].translation - op.centre;
        }
        Ok(op)
    }

    /// An operator whose motion follows another [`MotionModel`] than the
    /// profile's move-and-wait (same profile scale, tremor, glove fit and
    /// noise). [`MotionModel::MoveAndWait`] gives exactly
    /// [`Operator::new`]'s samples; the other families draw their plan from
    /// a stream of their own, seeded from `seed`.
    pub fn with_motion(
        profile: OperatorProfile,
        object: ObjectSpec,
        task: TaskSpec,
        seed: u64,
        motion: MotionModel,
    ) -> Result<Self> {
        let mut op = Self::new(profile, object, task, seed)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6D6F_7469_6F6E_0001);
        op.trajectory = Trajectory::plan(motion, &op.profile, op.task.duration_s, &mut rng);
        Ok(op)
    }

    /// An operator following prompts instead of moving at random: at each
    /// `(t, angle)` (s from the task start, rad about the task's axis) it
    /// reacts after the profile's `reaction_s` and turns to `angle` at the
    /// profile's speed and onset, then holds it (with the profile's tremor
    /// and noise) until the next prompt. This is how the synthetic operator
    /// performs a calibration routine.
    pub fn scripted(
        profile: OperatorProfile,
        object: ObjectSpec,
        task: TaskSpec,
        seed: u64,
        prompts: &[(f64, f64)],
    ) -> Result<Self> {
        let mut op = Self::new(profile, object, task, seed)?;
        let p = &op.profile;
        let mut a = 0.0f64;
        op.moves = prompts
            .iter()
            .map(|&(t, to)| {
                let start = t + p.reaction_s;
                let dur = (1.875 * (to - a).abs() / p.peak_speed).max(p.min_move_s);
                let m = Move { start, end: start + dur, from: a, to };
                a = to;
                m
            })
            .collect();
        op.move_idx = 0;
        Ok(op)
    }

    /// The profile.
    pub fn profile(&self) -> &OperatorProfile {
        &self.profile
    }

    /// The object.
    pub fn object(&self) -> &ObjectSpec {
        &self.object
    }

    /// The task.
    pub fn task(&self) -> &TaskSpec {
        &self.task
    }

    /// Object centre in the glove's palm frame (m).
    pub fn object_centre(&self) -> Vector3<f64> {
        self.centre
    }

    /// The noiseless glove configuration of the last sample (the IK fit).
    pub fn joint_positions(&self) -> &[f64; GLOVE_ENCODERS] {
        &self.q
    }

    /// The object angle (rad) about the task axis at time `t` (s from the
    /// task start), without tremor.
    pub fn planned_angle(&mut self, t: f64) -> f64 {
        if let Some(tr) = &self.trajectory {
            return tr.angle(t);
        }
        while self.move_idx + 1 < self.moves.len() && t >= self.moves[self.move_idx + 1].start {
            self.move_idx += 1;
        }
        let Some(m) = self.moves.get(self.move_idx) else { return 0.0 };
        if t < m.start {
            // Before the first move.
            return m.from;
        }
        if t >= m.end {
            return m.to;
        }
        let tau = ((t - m.start) / (m.end - m.start)).clamp(0.0, 1.0);
        m.from + (m.to - m.from) * profile_shape(tau, self.profile.onset)
    }

    fn tremor(&self, t: f64) -> f64 {
        let p = &self.profile;
        let m = 0.75 + 0.25 * (std::f64::consts::TAU * 0.37 * t + self.tremor_mod_phase).sin();
        p.tremor_amp * m * (std::f64::consts::TAU * p.tremor_hz * t + self.tremor_phase).sin()
    }

    /// Fits the glove to the contacts rotated by `angle` about the axis.
    #[allow(clippy::needless_range_loop)]
    fn solve(&mut self, angle: f64, iterations: usize) -> Result<()> {
        let r = exp_so3(&(self.axis * angle));
        let mut last_err = [f64::INFINITY; 5];
        for _ in 0..iterations {
            frames_forward_kinematics(&self.model, &mut self.data, &self.q)?;
            for c in 0..5 {
                let target = self.centre + r * self.contacts[c];
                let e = target - self.data.omf[self.tips[c]].translation;
                // Where the target is out of reach, a lightly damped step can
                // overshoot the least-squares fit and flip between two
                // configurations sample after sample (a thumb chattered
                // by 0.04 rad at every sample while the object was still):
                // an iteration that did not reduce the error raises the
                // damping, one that did lowers it.
                let en = e.norm();
                self.lambda[c] = if en < last_err[c] {
                    (0.5 * self.lambda[c]).max(IK_LAMBDA)
                } else {
                    (4.0 * self.lambda[c]).min(IK_MAX_LAMBDA)
                };
                last_err[c] = en;
                frame_chain_jacobian(
                    &self.model,
                    &self.data,
                    self.tips[c],
                    ReferenceFrame::LocalWorldAligned,
                    self.jac[c].as_view_mut(),
                )?;
                let n = self.chains[c].len();
                self.dq.resize(n, 0.0);
                // Bounded least squares by active set: a joint the step would
                // push past its stop moves onto the stop and leaves the
                // solve; the other joints of the chain take up what remains
                // of the error (a finger on its stop is a shorter chain).
                let mut e = e;
                let mut fixed = 0usize;
                // A joint resting on its stop whose descent direction
                // (`J_iᵀ e`) points into the stop stays there: released, the
                // damped step of the whole chain can move it off the stop
                // and the next iteration back on, a cycle of a few samples
                // (a thumb that cannot reach its target chattered on its
                // stop at 10-20 rad/s).
                for (i, &iv) in self.chains[c].iter().enumerate() {
                    let g = self.jac[c].fixed_view::<3, 1>(0, i).dot(&e);
                    let at_lower = self.q[iv] <= self.lower[iv] && g < 0.0;
                    let at_upper = self.q[iv] >= self.upper[iv] && g > 0.0;
                    if at_lower || at_upper {
                        self.jac[c].column_mut(i).fill(0.0);
                        fixed |= 1 << i;
                    }
                }
                for _ in 0..=n {
                    self.dls[c].solve(self.jac[c].rows(0, 3), e.as_slice(), self.lambda[c], &mut self.dq)?;
                    let over = self.chains[c].iter().enumerate().find(|&(i, &iv)| {
                        fixed & (1 << i) == 0 && !(self.lower[iv]..=self.upper[iv]).contains(&(self.q[iv] + self.dq[i]))
                    });
                    let Some((i, &iv)) = over else { break };
                    let to_stop = (self.q[iv] + self.dq[i]).clamp(self.lower[iv], self.upper[iv]) - self.q[iv];
                    self.q[iv] += to_stop;
                    e -= self.jac[c].fixed_view::<3, 1>(0, i) * to_stop;
                    self.jac[c].column_mut(i).fill(0.0);
                    fixed |= 1 << i;
                }
                // A 2-DoF finger cannot reach every 3-D target; near such a
                // configuration the least-squares step can flip between two
                // branches sample after sample. Bounding the step keeps the
                // fit on one branch (a trust region).
                let norm = self.dq.iter().map(|x| x * x).sum::<f64>().sqrt();
                if norm > IK_MAX_STEP {
                    self.dq.iter_mut().for_each(|x| *x *= IK_MAX_STEP / norm);
                }
                for (i, &iv) in self.chains[c].iter().enumerate() {
                    self.q[iv] = (self.q[iv] + self.dq[i]).clamp(self.lower[iv], self.upper[iv]);
                }
            }
        }
        Ok(())
    }

    fn encode(&mut self) -> [f64; GLOVE_ENCODERS] {
        let levels = ((1u32 << ENCODER_BITS) - 1) as f64;
        let mut out = [0.0; GLOVE_ENCODERS];
        for (i, o) in out.iter_mut().enumerate() {
            let z: f64 = StandardNormal.sample(&mut self.rng);
            let (lo, hi) = (self.lower[i], self.upper[i]);
            let step = (hi - lo) / levels;
            let x = (self.q[i] + self.profile.noise_std * z).clamp(lo, hi);
            *o = lo + ((x - lo) / step).round() * step;
        }
        out
    }

    /// The next sample; `None` after the task's last.
    pub fn step(&mut self) -> Result<Option<GloveSample>> {
        if self.k >= self.n {
            return Ok(None);
        }
        let t = self.k as f64 / self.task.rate_hz;
        let angle = self.planned_angle(t) + self.tremor(t);
        self.solve(angle, IK_ITERATIONS)?;
        let encoders = self.encode();
        let mut truth = [0.0; 3];
        truth[self.task.axis.index()] = angle;
        let stamp_ns = self.task.start_ns + (t * 1e9).round() as u64;
        let s = GloveSample {
            header: Header { seq: self.k as u64, stamp_ns },
            encoders,
            truth_rotation: truth,
            has_truth: 1,
            task: self.task.task_id,
        };
        self.k += 1;
        Ok(Some(s))
    }
}

impl GloveSource for Operator {
    fn next_sample(&mut self) -> Result<Option<GloveSample>> {
        self.step()
    }

    fn is_exhausted(&self) -> bool {
        self.k >= self.n
    }
}

/// The move profile: minimum jerk on a warped time, `mj(τ^onset)`.
pub fn profile_shape(tau: f64, onset: f64) -> f64 {
    let u = tau.clamp(0.0, 1.0).powf(onset);
    u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
}

fn plan(p: &OperatorProfile, task: &TaskSpec, rng: &mut ChaCha8Rng) -> Vec<Move> {
    let mut moves = Vec::new();
    let mut t = p.reaction_s;
    let mut a = 0.0f64;
    while t < task.duration_s {
        // A target at least min_step·amplitude away from the current angle.
        let mut to = a;
        for _ in 0..16 {
            to = p.amplitude * (2.0 * rng.random::<f64>() - 1.0);
            if (to - a).abs() >= p.min_step * p.amplitude {
                break;
            }
        }
        let dur = (1.875 * (to - a).abs() / p.peak_speed).max(p.min_move_s);
        moves.push(Move { start: t, end: t + dur, from: a, to });
        let pause = p.pause_min_s + (p.pause_max_s - p.pause_min_s).max(0.0) * rng.random::<f64>();
        t += dur + pause;
        a = to;
    }
    moves
}

fn check(p: &OperatorProfile, o: &ObjectSpec, t: &TaskSpec) -> Result<()> {
    let bad = |what, why: &str| Err(GloveError::Config { what, why: why.to_string() });
    if !(t.rate_hz.is_finite() && t.rate_hz > 0.0 && t.rate_hz <= 10_000.0) {
        return bad("task.rate_hz", "must be in (0, 10000]");
    }
    if !(t.duration_s.is_finite() && t.duration_s >= 0.0) {
        return bad("task.duration_s", "must be finite and >= 0");
    }
    if !(o.size.is_finite() && (0.01..=0.2).contains(&o.size)) {
        return bad("object.size", "must be in [0.01, 0.2] m");
    }
    let pos = [p.peak_speed, p.amplitude, p.min_move_s, p.onset, p.tremor_hz];
    if pos.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
        return bad("profile", "speed, amplitude, min_move_s, onset and tremor_hz must be finite and > 0");
    }
    let nonneg = [p.pause_min_s, p.pause_max_s, p.reaction_s, p.tremor_amp, p.noise_std, p.min_step];
    if nonneg.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
        return bad("profile", "pauses, tremor, noise and min_step must be finite and >= 0");
    }
    Ok(())
}
