//! Algorithm 2 of the paper: glove joint rates to the object's goal pose.

use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, Vector3};
use telehand_kinematics::linalg::pseudo_inverse;
use telehand_kinematics::spatial::{exp_so3, log_so3, skew};
use telehand_kinematics::{
    Data, FrameId, JointId, JointKind, Model, ReferenceFrame, frame_jacobian, frames_forward_kinematics,
};
use telehand_msgs::{GLOVE_ENCODERS, GloveSample};

use crate::rodrigues::rodrigues;
use crate::{
    Binding, ContactModel, Estimate, EstimatorConfig, Integration, IntentError, JitterFilter, RejectCounts, Result,
};

/// The glove model, embedded.
pub const GLOVE_URDF: &str = include_str!("../../../urdf/dexmo_glove_left.urdf");
/// The hand model, embedded.
pub const HAND_URDF: &str = include_str!("../../../urdf/allegro_hand_right.urdf");

/// The glove's fingertip frames, one per chain: index, middle, ring,
/// little, thumb ([`ContactModel::Glove`] uses all five).
pub const GLOVE_TIPS: [&str; 5] = ["index_tip", "middle_tip", "ring_tip", "little_tip", "thumb_tip"];

/// Rows of the glove-measured object Jacobian: three per fingertip.
const TIP_ROWS: usize = 3 * GLOVE_TIPS.len();

/// The object the glove holds, as the estimator tracks it (glove frame,
/// unmirrored, uncalibrated): the contacts where the fingertips were when
/// it was grasped, turned by the integrated rotation about their centroid
/// then. It turns but does not move: a translation integrated from the
/// twists random-walks with the encoders' noise (the palm holds the object
/// in place; the estimate is rotation-only by default).
#[derive(Clone, Debug)]
struct Held {
    /// The contacts' centroid at the grasp.
    centre: Vector3<f64>,
    /// The rotation since the grasp.
    rotation: Matrix3<f64>,
    /// The contacts relative to the centre at the grasp.
    contacts: [Vector3<f64>; 5],
}

impl Held {
    fn contact(&self, c: usize) -> Vector3<f64> {
        self.centre + self.rotation * self.contacts[c]
    }
}

/// Fingertip speeds stay within this factor of the contact's (either way):
/// beyond it the held contact and the glove disagree, and the model, not
/// the motion, is wrong.
const REACH_SCALE_BOUND: f64 = 2.0;

/// A fingertip this far (m) from its held contact, along the directions
/// its chain can move, counts half in the fit: a finger on its stops, or
/// off the object, no longer measures the contact's motion.
const TRACKING_M: f64 = 0.005;

/// Two joint axes closer than this (m) meet: a 2-DoF finger on them keeps
/// its fingertip on a sphere about the meeting point.
const CONCURRENT_AXES_M: f64 = 1e-4;

/// [`ContactModel::Glove`]: the glove's own kinematics and the buffers of
/// the per-sample least-squares fit.
#[derive(Clone, Debug)]
struct GloveGrasp {
    model: Model,
    data: Data,
    tips: [FrameId; 5],
    /// Each tip's chain: the joints that move it, root first.
    chains: [Vec<JointId>; 5],
    held: Option<Held>,
    jac: DMatrix<f64>,
    q_mid: Vec<f64>,
    /// Joint limits, and the band inside them where a joint rests on its
    /// stop ([`EstimatorConfig::stop_band_rad`]).
    lower: [f64; GLOVE_ENCODERS],
    upper: [f64; GLOVE_ENCODERS],
    stop_band: f64,
    /// Per-component signs that take a glove-frame vector and rotation
    /// vector (a pseudo-vector) into the hand's frame: the binding's mirror.
    mirror_vector: Vector3<f64>,
    mirror_rotation: Vector3<f64>,
}

impl GloveGrasp {
    fn new(glove: &Model, binding: &Binding, stop_band_rad: f64) -> Result<Self> {
        let mut tips = [0; 5];
        for (t, name) in tips.iter_mut().zip(GLOVE_TIPS) {
            *t = glove.frame_id(name)?;
        }
        let mut lower = [0.0; GLOVE_ENCODERS];
        let mut upper = [0.0; GLOVE_ENCODERS];
        for (i, j) in glove.joints[1..].iter().enumerate() {
            lower[i] = j.limits.lower;
            upper[i] = j.limits.upper;
        }
        let chains = tips.map(|t| glove.frame_support(t).to_vec());
        Ok(Self {
            model: glove.clone(),
            data: Data::new(glove),
            tips,
            chains,
            held: None,
            jac: DMatrix::zeros(6, glove.nv),
            q_mid: vec![0.0; glove.nv],
            lower,
            upper,
            stop_band: stop_band_rad,
            mirror_vector: binding.mirror_vector(&Vector3::repeat(1.0)),
            mirror_rotation: binding.mirror_rotation(&Vector3::repeat(1.0)),
        })
    }

    /// Whether glove joint `i` rests on its stop in both readings.
    fn on_stop(&self, prev: &[f64; GLOVE_ENCODERS], now: &[f64; GLOVE_ENCODERS], i: usize) -> bool {
        let band = self.stop_band;
        let at_lower = prev[i] <= self.lower[i] + band && now[i] <= self.lower[i] + band;
        let at_upper = prev[i] >= self.upper[i] - band && now[i] >= self.upper[i] - band;
        at_lower || at_upper
    }

    /// Fingertip `c`'s reach: how fast it moves for a unit speed of its
    /// contact along the surface its chain can reach, and where along the
    /// glove's measurement that contact is. A finger whose two free joints
    /// meet in a point (a Dexmo finger: split and bend at the knuckle)
    /// keeps its tip on a sphere about that point, so it measures the
    /// contact's *direction* from the knuckle, not its distance: a contact
    /// turned off that sphere (an object turned far) moves the tip at
    /// `ρ / |contact − knuckle|` of its speed across it, and the contact
    /// lies on the ray through the tip at the held contact's distance. One
    /// free revolute joint: a circle about its axis and the same ratio of
    /// distances from the axis. Any other chain: 1, at the tip.
    fn reach(
        &self,
        c: usize,
        held: &Vector3<f64>,
        prev: &[f64; GLOVE_ENCODERS],
        now: &[f64; GLOVE_ENCODERS],
    ) -> (f64, Vector3<f64>) {
        let tip = self.data.omf[self.tips[c]].translation;
        let at_tip = (1.0, tip);
        let mut axes = [(Vector3::zeros(), Vector3::zeros()); 2];
        let mut free = 0;
        for &j in &self.chains[c] {
            let joint = &self.model.joints[j];
            let axis = match joint.kind {
                JointKind::Universe => continue,
                JointKind::Revolute { axis } => axis,
                JointKind::Prismatic { .. } => return at_tip,
            };
            if self.on_stop(prev, now, joint.idx_v) {
                continue;
            }
            if free == axes.len() {
                return at_tip;
            }
            let frame = &self.data.omi[j];
            axes[free] = (frame.translation, frame.rotation * axis);
            free += 1;
        }
        // The centre the tip turns about (the knuckle, or the foot of the
        // tip on the one axis) and the held contact's distance from it
        // across the same surface.
        let (centre, contact_centre) = match free {
            1 => {
                let (o, a) = axes[0];
                let foot = |x: &Vector3<f64>| o + a * a.dot(&(x - o));
                (foot(&tip), foot(held))
            }
            2 => {
                // The closest points of the two axis lines.
                let ((o1, a1), (o2, a2)) = (axes[0], axes[1]);
                let n = a1.cross(&a2);
                if n.norm_squared() < 1e-12 {
                    return at_tip;
                }
                let w = o2 - o1;
                let (p1, p2) = (
                    o1 + a1 * (w.cross(&a2).dot(&n) / n.norm_squared()),
                    o2 + a2 * (w.cross(&a1).dot(&n) / n.norm_squared()),
                );
                if (p1 - p2).norm() > CONCURRENT_AXES_M {
                    return at_tip;
                }
                let knuckle = 0.5 * (p1 + p2);
                (knuckle, knuckle)
            }
            _ => return at_tip,
        };
        let (reach, dist) = ((tip - centre).norm(), (held - contact_centre).norm());
        if !(reach > 1e-6 && dist > 1e-6) {
            return at_tip;
        }
        let scale = (reach / dist).clamp(1.0 / REACH_SCALE_BOUND, REACH_SCALE_BOUND);
        (scale, centre + (tip - centre) / scale)
    }

    /// Forgets the held object: the next twist grasps it where the
    /// fingertips are.
    fn release(&mut self) {
        self.held = None;
    }

    /// The operator's object twist `[v; ω]` (hand frame) from two
    /// successive encoder readings `dt` apart: fingertip positions and
    /// Jacobians at the midpoint configuration, fingertip velocities
    /// `J_c q̇`, and the weighted least-squares rigid twist
    /// `v_c = w_c s_c P_c (v + ω × (p_c − p̄))`: `p_c` the fingertip, `p̄`
    /// their centroid (it only shifts v, never ω); `P_c` the projection onto
    /// the span of the chain's Jacobian; `s_c` the [`Self::reach`] of the
    /// held contact; `w_c` less where the tip has left it.
    fn twist(
        &mut self,
        prev: &[f64; GLOVE_ENCODERS],
        now: &[f64; GLOVE_ENCODERS],
        dt: f64,
        rcond: f64,
    ) -> Result<[f64; 6]> {
        for i in 0..GLOVE_ENCODERS {
            self.q_mid[i] = 0.5 * (prev[i] + now[i]);
        }
        frames_forward_kinematics(&self.model, &mut self.data, &self.q_mid)?;
        let held = match self.held.take() {
            Some(h) => h,
            None => {
                let tips = self.tips.map(|f| self.data.omf[f].translation);
                let centre = tips.iter().sum::<Vector3<f64>>() / 5.0;
                Held { centre, rotation: Matrix3::identity(), contacts: tips.map(|t| t - centre) }
            }
        };
        let mut a = SMatrix::<f64, TIP_ROWS, 6>::zeros();
        let mut b = SVector::<f64, TIP_ROWS>::zeros();
        // Per fingertip: the projection onto its chain's span, its reach
        // scale, its contact as measured and its weight.
        let mut proj = [Matrix3::zeros(); 5];
        let mut scale = [1.0; 5];
        let mut contact = [Vector3::zeros(); 5];
        let mut weight = [1.0; 5];
        for (c, &f) in self.tips.iter().enumerate() {
            frame_jacobian(&self.model, &self.data, f, ReferenceFrame::LocalWorldAligned, self.jac.as_view_mut())?;
            // A joint resting on its stop in both readings cannot follow the
            // object past it: its column leaves the span, so the direction
            // it would have measured is not read as "no motion".
            for i in 0..GLOVE_ENCODERS {
                if self.on_stop(prev, now, i) {
                    self.jac.column_mut(i).fill(0.0);
                }
            }
            // The glove sees a fingertip's motion only within the span of
            // its chain's Jacobian (a 2-DoF finger moves on a surface): the
            // rigid-body rows are projected onto that span, so the part of
            // the object's motion the finger cannot follow is not read as
            // "no motion" (which would shrink ω).
            let lin = self.jac.fixed_view::<3, GLOVE_ENCODERS>(0, 0);
            let jjt: Matrix3<f64> = lin * lin.transpose();
            let eig = jjt.symmetric_eigen();
            let top = eig.eigenvalues.max();
            for k in 0..3 {
                if eig.eigenvalues[k] > 1e-3 * top {
                    let u = eig.eigenvectors.column(k);
                    proj[c] += u * u.transpose();
                }
            }
            let held_contact = held.contact(c);
            let off = (proj[c] * (held_contact - self.data.omf[f].translation)).norm() / TRACKING_M;
            weight[c] = 1.0 / (1.0 + off * off);
            (scale[c], contact[c]) = self.reach(c, &held_contact, prev, now);
            for r in 0..3 {
                let mut v = 0.0;
                for i in 0..GLOVE_ENCODERS {
                    v += lin[(r, i)] * (now[i] - prev[i]);
                }
                b[3 * c + r] = weight[c] * v / dt;
            }
        }
        // The lever arms: the contacts as the glove measures them now.
        let centroid = contact.iter().sum::<Vector3<f64>>() / 5.0;
        for c in 0..contact.len() {
            let mut row = SMatrix::<f64, 3, 6>::zeros();
            row.fixed_view_mut::<3, 3>(0, 0).copy_from(&Matrix3::identity());
            row.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(&(contact[c] - centroid))));
            a.fixed_view_mut::<3, 6>(3 * c, 0).copy_from(&(weight[c] * scale[c] * proj[c] * row));
        }
        // The least-squares twist by the pseudo-inverse of `a`, through the
        // eigen decomposition of `aᵀa` (6 x 6; its eigenvalues are the
        // squared singular values of `a`, so the rank threshold `rcond`
        // relative to the largest singular value is `rcond²` relative to
        // the largest eigenvalue). The step is 1.38 x faster than with the
        // 15 x 6 SVD (BENCHMARKS.md).
        let ata = a.transpose() * a;
        let atb = a.transpose() * b;
        let eig = ata.symmetric_eigen();
        let floor = rcond * rcond * eig.eigenvalues.max();
        let mut x = SVector::<f64, 6>::zeros();
        for k in 0..6 {
            let l = eig.eigenvalues[k];
            if l > floor {
                let u = eig.eigenvectors.column(k);
                x += u * (u.dot(&atb) / l);
            }
        }
        let (v, w) = (Vector3::new(x[0], x[1], x[2]), Vector3::new(x[3], x[4], x[5]));
        self.held = Some(Held { rotation: exp_so3(&(w * dt)) * held.rotation, ..held });
        let v = self.mirror_vector.component_mul(&v);
        let w = self.mirror_rotation.component_mul(&w);
        Ok([v.x, v.y, v.z, w.x, w.y, w.z])
    }
}

/// The intent estimator (the paper's Algorithm 2, without the predictor).
///
/// At construction, from the hand model at the reference grasp
/// ([`EstimatorConfig::hand_reference`]):
/// - `J_HG` (3p x k, p hand chains, k glove encoders): column `g` is the
///   sum over the hand joints `h` bound to encoder `g` of
///   `sign · gain · (linear rows of the hand's fingertip Jacobian, column
///   h)`: the hypothetical fingertip velocities of the glove's joint rates
///   superposed on the hand's chains (the bound hand screws);
/// - the contacts `r_i` = the hand's fingertip positions and the object
///   centre `p_o` = their centroid;
/// - `J_o` (3p x 6), rows `[I  −[r_i − p_o]×]` (`v_i = v + ω × (r_i − p_o)`),
///   and `pinv(J_o)` by SVD with a rank threshold.
///
/// Per sample ([`IntentEstimator::step`], no allocation): validate, `q̇'` =
/// encoder difference / dt (dt from the time stamps), `$_HG = J_HG q̇'`,
/// `$'_o = pinv(J_o) $_HG = [v; ω]`, then `d += v dt` (unless rotation
/// only), `θ += ω dt` and `R = Rodrigues(θ)` (paper) or `R ← exp([ω] dt) R`
/// (SO(3)). The first sample, and the first after a gap longer than
/// `max_gap_s`, only anchors the differencing.
#[derive(Clone, Debug)]
pub struct IntentEstimator {
    config: EstimatorConfig,
    lower: [f64; GLOVE_ENCODERS],
    upper: [f64; GLOVE_ENCODERS],
    j_hg: DMatrix<f64>,
    j_o: DMatrix<f64>,
    pinv_j_o: DMatrix<f64>,
    contacts: Vec<Vector3<f64>>,
    centre: Vector3<f64>,
    qdot: DVector<f64>,
    s_hg: DVector<f64>,
    twist: DVector<f64>,
    last: Option<(u64, [f64; GLOVE_ENCODERS])>,
    theta: Vector3<f64>,
    rotation: Matrix3<f64>,
    displacement: Vector3<f64>,
    estimate: Estimate,
    counts: RejectCounts,
    glove_grasp: Option<Box<GloveGrasp>>,
    jitter: JitterFilter<GLOVE_ENCODERS>,
    calibration: Matrix3<f64>,
    glove_name: String,
}

impl IntentEstimator {
    /// The shipped Dexmo-to-Allegro estimator.
    ///
    /// ```
    /// use telehand_intent::{EstimatorConfig, IntentEstimator};
    /// let est = IntentEstimator::dexmo_allegro(EstimatorConfig::default())?;
    /// assert_eq!(est.hand_twist_jacobian().shape(), (12, 11));
    /// # Ok::<(), telehand_intent::IntentError>(())
    /// ```
    pub fn dexmo_allegro(config: EstimatorConfig) -> Result<Self> {
        let glove = Model::from_urdf_str(GLOVE_URDF)?;
        let hand = Model::from_urdf_str(HAND_URDF)?;
        Self::new(&Binding::dexmo_to_allegro(), &glove, &hand, config)
    }

    /// An estimator for a binding between a glove and a hand model.
    pub fn new(binding: &Binding, glove: &Model, hand: &Model, config: EstimatorConfig) -> Result<Self> {
        if glove.nv != GLOVE_ENCODERS {
            return Err(IntentError::Config { what: "glove model", why: format!("{} joints, expected 11", glove.nv) });
        }
        if config.hand_reference.len() != hand.nv || config.hand_reference.iter().any(|x| !x.is_finite()) {
            return Err(IntentError::Config {
                what: "hand_reference",
                why: format!("needs {} finite values, got {}", hand.nv, config.hand_reference.len()),
            });
        }
        let pos = [config.rcond, config.max_gap_s];
        let non_negative = [config.range_margin, config.stop_band_rad];
        if pos.iter().any(|x| !(x.is_finite() && *x > 0.0))
            || non_negative.iter().any(|x| !(x.is_finite() && *x >= 0.0))
        {
            return Err(IntentError::Config {
                what: "estimator",
                why: "rcond and max_gap_s must be > 0, range_margin and stop_band_rad >= 0".into(),
            });
        }
        let resolved = binding.resolve(glove, hand)?;
        let p = resolved.tips.len();
        let mut data = Data::new(hand);
        frames_forward_kinematics(hand, &mut data, &config.hand_reference)?;
        let mut jac = vec![DMatrix::zeros(6, hand.nv); p];
        let mut contacts = Vec::with_capacity(p);
        for (c, &(ht, _)) in resolved.tips.iter().enumerate() {
            frame_jacobian(hand, &data, ht, ReferenceFrame::LocalWorldAligned, jac[c].as_view_mut())?;
            contacts.push(data.omf[ht].translation);
        }
        let mut j_hg = DMatrix::zeros(3 * p, GLOVE_ENCODERS);
        for &(c, gi, hv, k) in &resolved.terms {
            for r in 0..3 {
                j_hg[(3 * c + r, gi)] += k * jac[c][(r, hv)];
            }
        }
        let centre = contacts.iter().sum::<Vector3<f64>>() / p as f64;
        let mut j_o = DMatrix::zeros(3 * p, 6);
        for (c, r) in contacts.iter().enumerate() {
            let s = -skew(&(r - centre));
            for a in 0..3 {
                j_o[(3 * c + a, a)] = 1.0;
                for b in 0..3 {
                    j_o[(3 * c + a, 3 + b)] = s[(a, b)];
                }
            }
        }
        let pinv_j_o = pseudo_inverse(&j_o, config.rcond);
        let mut lower = [0.0; GLOVE_ENCODERS];
        let mut upper = [0.0; GLOVE_ENCODERS];
        for (i, j) in glove.joints[1..].iter().enumerate() {
            lower[i] = j.limits.lower - config.range_margin;
            upper[i] = j.limits.upper + config.range_margin;
        }
        let glove_grasp = match config.contacts {
            ContactModel::Paper => None,
            ContactModel::Glove => Some(Box::new(GloveGrasp::new(glove, binding, config.stop_band_rad)?)),
        };
        Ok(Self {
            glove_grasp,
            jitter: JitterFilter::new(config.jitter),
            calibration: Matrix3::identity(),
            glove_name: glove.name.clone(),
            config,
            lower,
            upper,
            j_hg,
            j_o,
            pinv_j_o,
            contacts,
            centre,
            qdot: DVector::zeros(GLOVE_ENCODERS),
            s_hg: DVector::zeros(3 * p),
            twist: DVector::zeros(6),
            last: None,
            theta: Vector3::zeros(),
            rotation: Matrix3::identity(),
            displacement: Vector3::zeros(),
            estimate: Estimate::default(),
            counts: RejectCounts::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &EstimatorConfig {
        &self.config
    }

    /// The glove model's name (its URDF robot name), which a calibration
    /// file must name.
    pub fn glove_name(&self) -> &str {
        &self.glove_name
    }

    /// Applies an operator's calibration `M` from now on: every angular
    /// velocity becomes `M ω` before it is integrated (identity: none).
    pub fn set_calibration(&mut self, m: Matrix3<f64>) {
        self.calibration = m;
    }

    /// The calibration applied.
    pub fn calibration(&self) -> &Matrix3<f64> {
        &self.calibration
    }

    /// `J_HG`: glove joint rates to hypothetical hand fingertip velocities
    /// (3p x 11).
    pub fn hand_twist_jacobian(&self) -> &DMatrix<f64> {
        &self.j_hg
    }

    /// `J_o`: object twist `[v; ω]` to contact velocities (3p x 6).
    pub fn object_jacobian(&self) -> &DMatrix<f64> {
        &self.j_o
    }

    /// `pinv(J_o)` (6 x 3p).
    pub fn object_jacobian_pinv(&self) -> &DMatrix<f64> {
        &self.pinv_j_o
    }

    /// The contact points `r_i` (hand palm frame, m).
    pub fn contacts(&self) -> &[Vector3<f64>] {
        &self.contacts
    }

    /// The object centre `p_o` (m).
    pub fn object_centre(&self) -> Vector3<f64> {
        self.centre
    }

    /// The counts of accepted and rejected samples.
    pub fn counts(&self) -> RejectCounts {
        self.counts
    }

    /// The latest estimate.
    pub fn estimate(&self) -> &Estimate {
        &self.estimate
    }

    /// Re-zero: the goal pose returns to the identity and the next sample
    /// re-anchors the differencing; counters are kept.
    pub fn rezero(&mut self) {
        self.theta = Vector3::zeros();
        self.rotation = Matrix3::identity();
        self.displacement = Vector3::zeros();
        self.last = None;
        self.jitter.reset();
        if let Some(g) = self.glove_grasp.as_mut() {
            g.release();
        }
        self.estimate = Estimate::default();
    }

    /// Re-zero and clear the counters.
    pub fn reset(&mut self) {
        self.rezero();
        self.counts = RejectCounts::default();
    }

    fn validate(&mut self, s: &GloveSample) -> Result<()> {
        let seq = s.header.seq;
        for (i, &x) in s.encoders.iter().enumerate() {
            if !x.is_finite() {
                self.counts.non_finite += 1;
                return Err(IntentError::NonFinite { seq, encoder: i });
            }
        }
        for (i, &x) in s.encoders.iter().enumerate() {
            if x < self.lower[i] || x > self.upper[i] {
                self.counts.out_of_range += 1;
                return Err(IntentError::OutOfRange {
                    seq,
                    encoder: i,
                    value: x,
                    lower: self.lower[i],
                    upper: self.upper[i],
                });
            }
        }
        if let Some((last_ns, _)) = self.last
            && s.header.stamp_ns <= last_ns
        {
            self.counts.time_not_increasing += 1;
            return Err(IntentError::TimeNotIncreasing { seq, stamp_ns: s.header.stamp_ns, last_ns });
        }
        Ok(())
    }

    /// One glove sample in, the updated estimate out. A rejected sample
    /// changes nothing but its counter.
    #[allow(clippy::needless_range_loop)]
    pub fn step(&mut self, s: &GloveSample) -> Result<&Estimate> {
        self.validate(s)?;
        self.counts.accepted += 1;
        // The jitter filter runs on the accepted samples, and restarts where
        // the differencing re-anchors (the first sample, a gap).
        let gap = self.last.map(|(last_ns, _)| (s.header.stamp_ns - last_ns) as f64 * 1e-9);
        if gap.is_none_or(|g| g > self.config.max_gap_s) {
            self.jitter.reset();
        }
        let encoders = self.jitter.step(&s.encoders, gap.unwrap_or(0.0));
        let mut dt = 0.0;
        let mut omega = Vector3::zeros();
        let mut velocity = Vector3::zeros();
        // While the filter settles from its first sample onto a still hand
        // (after the first sample or a gap), its output's motion is not the
        // operator's: θ is held where it is, at zero from the start.
        let settling = self.jitter.settling();
        if let (Some((_, last_q)), Some(gap)) = (self.last, gap) {
            if gap > self.config.max_gap_s {
                self.counts.gaps += 1;
            } else {
                dt = gap;
                if let Some(g) = self.glove_grasp.as_mut() {
                    let x = g.twist(&last_q, &encoders, dt, self.config.rcond)?;
                    self.twist.copy_from_slice(&x);
                } else {
                    for i in 0..GLOVE_ENCODERS {
                        self.qdot[i] = (encoders[i] - last_q[i]) / dt;
                    }
                    self.s_hg.gemv(1.0, &self.j_hg, &self.qdot, 0.0);
                    self.twist.gemv(1.0, &self.pinv_j_o, &self.s_hg, 0.0);
                }
                if !settling {
                    omega = self.calibration * Vector3::new(self.twist[3], self.twist[4], self.twist[5]);
                    if !self.config.rotation_only {
                        velocity = Vector3::new(self.twist[0], self.twist[1], self.twist[2]);
                        self.displacement += velocity * dt;
                    }
                    match self.config.integration {
                        Integration::Paper => {
                            self.theta += omega * dt;
                            self.rotation = rodrigues(&self.theta);
                        }
                        Integration::So3 => {
                            self.rotation = exp_so3(&(omega * dt)) * self.rotation;
                            self.theta = log_so3(&self.rotation);
                        }
                    }
                }
            }
        }
        self.last = Some((s.header.stamp_ns, encoders));
        self.estimate = Estimate {
            seq: s.header.seq,
            stamp_ns: s.header.stamp_ns,
            dt,
            theta: self.theta,
            rotation: self.rotation,
            displacement: self.displacement,
            omega,
            velocity,
            filter_lag_s: self.jitter.measured_lag_s(),
        };
        Ok(&self.estimate)
    }
}
