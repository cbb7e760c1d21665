//! The reference grasp: where the fingertips hold the object.

use nalgebra::{DMatrix, Vector3};
use serde::{Deserialize, Serialize};
use telehand_kinematics::spatial::{Se3, so3::exp_so3};
use telehand_kinematics::{Data, Model, frames_forward_kinematics};

use crate::contact::Contact;
use crate::error::{ControllerError, Result};
use crate::finger::Finger;
use crate::finger_chain::{FingerChain, damped_solve};
use crate::object_model::ObjectModel;
use crate::object_shape::ObjectShape;

/// Radius of the Allegro fingertip spheres (m), from `urdf/README.md`.
pub const TIP_RADIUS: f64 = 0.012;

/// How to build a [`Grasp`]: the object, where its centre sits, and from
/// which direction each finger touches it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspSpec {
    /// The object.
    pub object: ObjectModel,
    /// Object centre in the palm frame `base_link` (m).
    pub centre: [f64; 3],
    /// Object orientation in the palm frame as a rotation vector (rad).
    pub orientation: [f64; 3],
    /// For each touching finger, the direction (palm-frame axes) from the
    /// object centre towards its contact; the contact is where that ray
    /// leaves the surface.
    pub contacts: Vec<(Finger, [f64; 3])>,
    /// Fingertip sphere radius (m).
    pub tip_radius: f64,
    /// Starting configuration for the fingertip inverse kinematics (`q`
    /// order of the model); `None` uses a moderate curl.
    pub seed: Option<Vec<f64>>,
}

impl GraspSpec {
    /// The default precision grasp: **thumb, index and middle** (the ring
    /// finger stays at its seed posture, off the object), object centred
    /// in front of the palm at [`TRIPOD_CENTRE`]. Index and middle touch
    /// from above (+z, slightly spread in y), the thumb from below. A
    /// cylinder lies with its axis along the palm's y axis (across the
    /// fingers), so the fingertips touch its curved side.
    pub fn tripod(object: ObjectModel) -> Self {
        Self::tripod_at(object, TRIPOD_CENTRE)
    }

    /// [`GraspSpec::tripod`] with the object centred at `centre` (palm
    /// frame, m).
    fn tripod_at(object: ObjectModel, centre: [f64; 3]) -> Self {
        let orientation = match object.shape {
            ObjectShape::Cylinder { .. } => [-std::f64::consts::FRAC_PI_2, 0.0, 0.0],
            _ => [0.0; 3],
        };
        Self {
            object,
            centre,
            orientation,
            contacts: vec![
                (Finger::Index, [-0.15, 0.45, 1.0]),
                (Finger::Middle, [-0.15, -0.45, 1.0]),
                (Finger::Thumb, [-0.3, 0.0, -1.0]),
            ],
            tip_radius: TIP_RADIUS,
            seed: None,
        }
    }
}

/// The object centre of [`GraspSpec::tripod`] in the palm frame (m): where
/// the tripod turns the objects furthest. 15 mm nearer the palm than the
/// first choice (0.105 m, which kept every joint at its reference furthest
/// from its limits), the fingers turn 44-70 mm cubes, spheres and
/// cylinders ±0.7 rad about every axis on the Rust plant; from 0.105 m,
/// index and middle stretch to a singularity from 0.5 rad about y (a
/// 60 mm cube turned 0.7 rad ended 0.37 rad short; 18 of the 42 turns of
/// `tests/closed_loop.rs::the_tripod_turns_its_objects_0_7_rad_about_every_axis`
/// missed).
pub const TRIPOD_CENTRE: [f64; 3] = [0.090, 0.035, 0.02];

/// How far the by-shape grasps ([`GraspSpec::for_shape`]) spread the index
/// and middle contacts across the palm (±y): their offset from the object's
/// centre as a share of its half-width there (a cube's half side, a
/// sphere's or a cylinder's radius).
pub const WIDE_TRIPOD_SPREAD: f64 = 0.8;

/// The object centre of the by-shape grasps ([`GraspSpec::for_shape`]) in
/// the palm frame (m), before [`ROUND_PALM_SHIFT`]: the tripod's first
/// centre, 15 mm further from the palm than [`TRIPOD_CENTRE`]. In MuJoCo
/// the tripod's centre was worse: with the goal fed directly
/// (docs/sim-objects.md) 31 of 36 runs reached the goal and 5 dropped (the
/// 45 mm cube and the 50 mm cylinder about y and z), against 35 and 1, and
/// through the whole pipeline (docs/fidelity-mujoco.md) the 50 mm ball
/// dropped about z where balls sat there.
pub const BY_SHAPE_CENTRE: [f64; 3] = [0.105, 0.035, 0.02];

/// How much nearer the palm (−x) than [`BY_SHAPE_CENTRE`]
/// [`GraspSpec::round_tripod`] holds an object (m): a ball, or a cylinder
/// across the fingers; a cylinder along them sits
/// [`ALONG_CYLINDER_PALM_SHIFT`] nearer still.
pub const ROUND_PALM_SHIFT: f64 = 0.01;

/// The further shift toward the palm of a cylinder lying along the fingers
/// (m). At [`ROUND_PALM_SHIFT`] alone, MuJoCo's 60 mm cylinder left the
/// grasp about y and missed holds about z through the whole pipeline; 4
/// and 8 mm further each held it (docs/fidelity-mujoco.md) at the
/// resolved rate's eta 4. At eta 5, 8 mm further, the index left it about
/// y at 0.15-0.2 rad, and it pivoted on the two contacts left and dropped
/// (on the ideal link with hold; with the 5g link and the attention-CNN,
/// for the hesitant and large-amplitude operators). 16 mm further, the four
/// cylinders' 96 runs over the 8 operators dropped none (2 at 8 mm), 84
/// reached every hold (80) and 46 were within 15 ms and 10 % (41); 20 mm
/// dropped none either (docs/fidelity-notes.md, stop 37).
pub const ALONG_CYLINDER_PALM_SHIFT: f64 = 0.016;

impl GraspSpec {
    /// The grasp planned for the object's shape (`slave.grasp = "by-shape"`):
    /// [`GraspSpec::wide_cube_tripod`] for cubes, [`GraspSpec::round_tripod`]
    /// for spheres and cylinders. Both are built for soft, slipping
    /// contacts (MuJoCo's, a real hand's); the default
    /// [`GraspSpec::tripod`] is the Rust plant's, whose contacts stick.
    pub fn for_shape(object: ObjectModel) -> Self {
        match object.shape {
            ObjectShape::Cube { .. } => Self::wide_cube_tripod(object),
            _ => Self::round_tripod(object),
        }
    }

    /// The default tripod at [`BY_SHAPE_CENTRE`] with index and middle
    /// spread wide across the top face ([`WIDE_TRIPOD_SPREAD`] of the half
    /// side each way).
    ///
    /// The thumb opposes index and middle along the palm's z, so a turn
    /// about z spins every contact about its normal. Only the index's and
    /// middle's sideways pushes, at their lever about z (their y offset from
    /// the centre), can overcome the contacts' torsional friction. The
    /// default's offset (0.45 of the half side) leaves a cube about z
    /// 235-490 ms behind the operator in MuJoCo (docs/fidelity-mujoco.md).
    pub fn wide_cube_tripod(object: ObjectModel) -> Self {
        let mut spec = Self::tripod_at(object, BY_SHAPE_CENTRE);
        for (finger, direction) in &mut spec.contacts {
            if *finger != Finger::Thumb {
                // The ray (x, y, 1) leaves the top face at y · side / 2.
                direction[1] = direction[1].signum() * WIDE_TRIPOD_SPREAD * direction[2];
            }
        }
        spec
    }

    /// The tripod for round objects (spheres, cylinders):
    /// - the object [`ROUND_PALM_SHIFT`] nearer the palm (−x) than
    ///   [`BY_SHAPE_CENTRE`], the index and middle contacts turned toward
    ///   +x (direction x component 0.3) and the thumb's straight up (0). The default tripod touches from slightly
    ///   −x (every inward normal has a +x part): on soft, slipping contacts
    ///   that squeezes a ball out of the hand (docs/sim-objects.md: 23 of
    ///   24 round-object runs dropped with it);
    /// - a cylinder lies across the fingers (its axis along the palm's y,
    ///   as in the default) when the spread contacts, and the fingertip
    ///   spheres on them, fit within its length: [`WIDE_TRIPOD_SPREAD`] of
    ///   the radius plus the tip radius at most half the length. A shorter
    ///   one lies along the fingers (its axis along the palm's x), so the
    ///   three fingertips wrap its round section as they wrap a ball's:
    ///   across, a short cylinder's contacts sit near its rims, and 44-50 mm
    ///   cylinders as long as wide dropped about every axis. Along the
    ///   fingers, a long one reaches into the palm (the 70-90 mm cylinders
    ///   of docs/sim-objects.md dropped or stalled on 7 of their 12 runs),
    ///   and it sits [`ALONG_CYLINDER_PALM_SHIFT`] nearer the palm still;
    /// - index and middle spread wide, [`WIDE_TRIPOD_SPREAD`] of the radius
    ///   each way across the palm, for the lever about z that
    ///   [`GraspSpec::wide_cube_tripod`] explains.
    pub fn round_tripod(object: ObjectModel) -> Self {
        let mut spec = Self::tripod_at(object, BY_SHAPE_CENTRE);
        spec.centre[0] -= ROUND_PALM_SHIFT;
        // Index and middle point along (0.3, ±y, 1); y puts the contact
        // `s` of the radius off the centre across the palm. On a ball the
        // ray leaves at r (0.3, y, 1) / |(0.3, y, 1)|; on a cylinder across
        // the fingers where its x-z part reaches r (y r / |(0.3, 1)|); on
        // one along them where its y-z part does (y r / |(y, 1)|).
        let s = WIDE_TRIPOD_SPREAD;
        let xz = (1.0f64 + 0.3 * 0.3).sqrt();
        let y = match object.shape {
            ObjectShape::Cylinder { radius, height } if s * radius + spec.tip_radius <= 0.5 * height => s * xz,
            ObjectShape::Cylinder { .. } => {
                spec.orientation = [0.0, std::f64::consts::FRAC_PI_2, 0.0];
                spec.centre[0] -= ALONG_CYLINDER_PALM_SHIFT;
                s / (1.0 - s * s).sqrt()
            }
            _ => s * xz / (1.0 - s * s).sqrt(),
        };
        for (finger, direction) in &mut spec.contacts {
            if *finger == Finger::Thumb {
                direction[0] = 0.0;
            } else {
                direction[0] = 0.3;
                direction[1] = direction[1].signum() * y;
            }
        }
        spec
    }
}

/// A grasp: the object, its pose and the fingertip contacts at a reference
/// hand configuration `q_ref` in which every fingertip sphere touches the
/// object's surface.
#[derive(Clone, Debug)]
pub struct Grasp {
    /// The object.
    pub object: ObjectModel,
    /// The object's pose (object frame to palm frame) at `q_ref`.
    pub reference_pose: Se3,
    /// The reference configuration (model `q` order).
    pub q_ref: Vec<f64>,
    /// The contacts, object frame.
    pub contacts: Vec<Contact>,
    /// Fingertip sphere radius (m).
    pub tip_radius: f64,
}

impl Grasp {
    /// Builds the grasp by placing each contact on the object's surface and
    /// solving each finger's inverse kinematics (damped least squares within
    /// the joint limits) so its tip sphere centre sits at
    /// `contact + r_tip · normal`. Fails if a fingertip ends more than
    /// 0.5 mm from its target or fewer than three fingers touch.
    pub fn build(model: &Model, spec: &GraspSpec) -> Result<Self> {
        if !spec.object.is_valid() {
            return Err(ControllerError::Grasp(format!("invalid object {:?}", spec.object)));
        }
        if spec.contacts.len() < 3 {
            return Err(ControllerError::Grasp("need at least three contacts".into()));
        }
        let rotation = exp_so3(&Vector3::from(spec.orientation));
        let pose = Se3::new(rotation, Vector3::from(spec.centre));
        let mut q = match &spec.seed {
            Some(s) => {
                crate::error::check_len("grasp seed", model.nv, s.len())?;
                s.clone()
            }
            None => default_seed(model)?,
        };
        let mut data = Data::new(model);
        let mut buf = DMatrix::zeros(6, 4);
        let mut contacts = Vec::with_capacity(spec.contacts.len());
        for &(finger, dir) in &spec.contacts {
            if contacts.iter().any(|c: &Contact| c.finger == finger) {
                return Err(ControllerError::Grasp(format!("{} listed twice", finger.name())));
            }
            let d_obj = rotation.transpose() * Vector3::from(dir);
            let (point, normal) = spec.object.shape.ray_exit(&d_obj);
            let tip_centre = point + normal * spec.tip_radius;
            let target = pose.transform_point(&tip_centre);
            let chain = FingerChain::new(model, finger)?;
            let err = solve_tip_ik(model, &mut data, &chain, &target, &mut q, &mut buf)?;
            if err > 5e-4 {
                return Err(ControllerError::Grasp(format!(
                    "{} cannot reach its contact on the {}: {:.1} mm short",
                    finger.name(),
                    spec.object.shape.label(),
                    err * 1e3
                )));
            }
            contacts.push(Contact { finger, point, normal, tip_centre });
        }
        Ok(Self { object: spec.object, reference_pose: pose, q_ref: q, contacts, tip_radius: spec.tip_radius })
    }

    /// The default three-finger grasp of `object` ([`GraspSpec::tripod`]).
    pub fn tripod(model: &Model, object: ObjectModel) -> Result<Self> {
        Self::build(model, &GraspSpec::tripod(object))
    }

    /// The fingers that touch the object, in contact order.
    pub fn fingers(&self) -> impl Iterator<Item = Finger> + '_ {
        self.contacts.iter().map(|c| c.finger)
    }

    /// The contacts' tip centres in the world for an object pose.
    pub fn tip_centres_world(&self, pose: &Se3) -> Vec<Vector3<f64>> {
        self.contacts.iter().map(|c| pose.transform_point(&c.tip_centre)).collect()
    }
}

/// A moderate curl: every finger joint at 30 % of its range, the thumb's
/// first joint near its upper limit (opposed to the fingers).
fn default_seed(model: &Model) -> Result<Vec<f64>> {
    let mut q = model.neutral_mid_range();
    for (i, finger) in Finger::ALL.iter().enumerate() {
        let chain = FingerChain::new(model, *finger)?;
        let fr: [f64; 4] = if i < 3 { [0.5, 0.35, 0.35, 0.3] } else { [0.9, 0.5, 0.3, 0.3] };
        for k in 0..4 {
            q[chain.idx[k]] = chain.lower[k] + fr[k] * (chain.upper[k] - chain.lower[k]);
        }
    }
    Ok(q)
}

/// Damped-least-squares position IK of one fingertip, in place on `q`;
/// returns the final distance to `target`.
pub(crate) fn solve_tip_ik(
    model: &Model,
    data: &mut Data,
    chain: &FingerChain,
    target: &Vector3<f64>,
    q: &mut [f64],
    buf: &mut DMatrix<f64>,
) -> Result<f64> {
    let margin = 0.02;
    let mut err = f64::INFINITY;
    for _ in 0..400 {
        frames_forward_kinematics(model, data, q)?;
        let e = target - chain.tip_position(data);
        err = e.norm();
        if err < 1e-7 {
            break;
        }
        let j = chain.tip_jacobian(model, data, buf)?;
        let step = if err > 0.01 { e * (0.01 / err) } else { e };
        let dq = damped_solve(&j, &step, 1e-4);
        for k in 0..4 {
            let i = chain.idx[k];
            q[i] = (q[i] + dq[k]).clamp(chain.lower[k] + margin, chain.upper[k] - margin);
        }
    }
    Ok(err)
}
