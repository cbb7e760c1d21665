//! What Foxglove's 3D panel draws without setup, recorded beside the
//! telehand streams: the hand, its object and the operator's goal.
//!
//! - `telehand/tf` (`foxglove.FrameTransforms`, one message per hand state
//!   the slave publishes): every joint of the URDF as a parent link → child
//!   link transform at the recorded joint angles, the kinematics crate's
//!   forward kinematics (`inv(oMf[parent]) · oMf[child]`), fixed joints
//!   (the fingertip frames) included; then `base_link` → `object` (the
//!   measured object pose `HandState::object`) and `base_link` →
//!   `goal_estimated` / `goal_predicted`, the goal the slave builds from the
//!   intent it had applied (`exp(θ) · R_ref` at the reference grasp's
//!   position, as `SlaveStage::goal_pose`; `θ` the intent's `theta` or
//!   `theta_predicted`; the newest intent recorded if that one was not;
//!   the reference grasp itself before any intent).
//! - `/robot_description` (a `std_msgs/String`-shaped `{"data": URDF}`):
//!   the name Foxglove's 3D panel reads a URDF from; its links are drawn at
//!   the frames above. The URDF is also an MCAP attachment (its file name,
//!   `application/xml`).
//! - `telehand/scene` (`foxglove.SceneUpdate`, once and then every second):
//!   the object's shape and size locked to `object`, and the same shape as
//!   translucent ghosts locked to the two goal frames.
//!
//! The schemas are written here from Foxglove's published field lists
//! (JSON encoding: times as `{sec, nsec}`, vectors and quaternions as
//! objects), covering exactly the fields these messages carry.

use anyhow::{Context, Result, bail};
use nalgebra::Vector3;
use serde::Serialize;
use serde_json::{Value, json};
use telehand_controller::{Grasp, ObjectShape};
use telehand_kinematics::spatial::{Se3, exp_so3};
use telehand_kinematics::{Data, FrameId, FrameKind, Model, frames_forward_kinematics};
use telehand_msgs::{HandState, Intent};

use crate::config::{Config, Resource};
use telehand_glove::Shape;

/// Topic of the hand's, the object's and the goals' frames.
pub const TF_TOPIC: &str = "telehand/tf";
/// Topic of the object and goal entities.
pub const SCENE_TOPIC: &str = "telehand/scene";
/// Topic Foxglove's 3D panel reads the URDF from.
pub const ROBOT_DESCRIPTION_TOPIC: &str = "/robot_description";
/// Frame of the measured object.
pub const OBJECT_FRAME: &str = "object";
/// Frame of the goal from the applied intent's estimate.
pub const GOAL_ESTIMATED_FRAME: &str = "goal_estimated";
/// Frame of the goal from the applied intent's prediction.
pub const GOAL_PREDICTED_FRAME: &str = "goal_predicted";
/// How often the scene entities are written again (ns of log time), so a
/// viewer that seeks or opens one part finds them.
pub const SCENE_PERIOD_NS: u64 = 1_000_000_000;

/// Intents remembered to find the one a hand state says was applied.
const RECENT_INTENTS: usize = 64;

/// `time` / `duration` in Foxglove's JSON encoding.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Stamp {
    /// Seconds.
    pub sec: u32,
    /// Nanoseconds, 0 ..= 999 999 999.
    pub nsec: u32,
}

impl Stamp {
    /// From nanoseconds.
    pub fn from_ns(ns: u64) -> Self {
        Self { sec: (ns / 1_000_000_000) as u32, nsec: (ns % 1_000_000_000) as u32 }
    }
}

/// `foxglove.Vector3`.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Vec3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `foxglove.Quaternion`.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Quat {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quat {
    fn default() -> Self {
        Self { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }
    }
}

/// `foxglove.FrameTransform`.
#[derive(Clone, Debug, Serialize)]
pub struct FrameTransform {
    /// When the transform holds.
    pub timestamp: Stamp,
    /// Parent frame.
    pub parent_frame_id: String,
    /// Child frame.
    pub child_frame_id: String,
    /// The child's origin in the parent frame (m).
    pub translation: Vec3,
    /// The child's orientation in the parent frame.
    pub rotation: Quat,
}

/// `foxglove.FrameTransforms`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct FrameTransforms {
    /// The transforms.
    pub transforms: Vec<FrameTransform>,
}

/// `{"data": ...}`, the shape of `std_msgs/String` (Foxglove's URDF source).
#[derive(Clone, Debug, Serialize)]
pub struct RobotDescription<'a> {
    /// The URDF document.
    pub data: &'a str,
}

/// An RGBA colour, 0 ..= 1.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Color {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
    /// Opacity.
    pub a: f64,
}

/// `foxglove.Pose`.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Pose {
    /// Position.
    pub position: Vec3,
    /// Orientation.
    pub orientation: Quat,
}

/// A cube or sphere primitive (`foxglove.CubePrimitive`, `SpherePrimitive`).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct BoxLike {
    /// Centre and orientation.
    pub pose: Pose,
    /// Extent along each axis (m): edges, or diameters.
    pub size: Vec3,
    /// Colour.
    pub color: Color,
}

/// `foxglove.CylinderPrimitive`.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Cylinder {
    /// Centre and orientation (axis along z).
    pub pose: Pose,
    /// Bounding box (m): diameters in x and y, height in z.
    pub size: Vec3,
    /// Bottom face diameter as a share of the box's.
    pub bottom_scale: f64,
    /// Top face diameter as a share of the box's.
    pub top_scale: f64,
    /// Colour.
    pub color: Color,
}

/// `foxglove.SceneEntity`, with the primitives telehand draws; the other
/// kinds are written as empty arrays.
#[derive(Clone, Debug, Serialize)]
pub struct SceneEntity {
    /// When it was written.
    pub timestamp: Stamp,
    /// The frame it is drawn in.
    pub frame_id: String,
    /// Replaces an earlier entity of the same id.
    pub id: String,
    /// Zero: until replaced.
    pub lifetime: Stamp,
    /// Follows its frame as the frame moves.
    pub frame_locked: bool,
    /// None.
    pub metadata: Vec<Value>,
    /// None.
    pub arrows: Vec<Value>,
    /// Cubes.
    pub cubes: Vec<BoxLike>,
    /// Spheres.
    pub spheres: Vec<BoxLike>,
    /// Cylinders.
    pub cylinders: Vec<Cylinder>,
    /// None.
    pub lines: Vec<Value>,
    /// None.
    pub triangles: Vec<Value>,
    /// None.
    pub texts: Vec<Value>,
    /// None.
    pub models: Vec<Value>,
}

/// `foxglove.SceneUpdate`.
#[derive(Clone, Debug, Serialize)]
pub struct SceneUpdate {
    /// None.
    pub deletions: Vec<Value>,
    /// Entities added or replaced.
    pub entities: Vec<SceneEntity>,
}

/// One URDF joint as a transform between its parent and child links.
#[derive(Clone, Debug)]
struct LinkEdge {
    parent: FrameId,
    child: FrameId,
}

/// The hand, its object and the goal as frames and entities, from the
/// slave's configuration (`slave.urdf`, `shape`, `size_m`,
/// `grasp_inset_m`). Everything is allocated at creation; a hand state
/// only updates numbers.
pub struct HandScene {
    model: Model,
    data: Data,
    edges: Vec<LinkEdge>,
    reference: Se3,
    shape: ObjectShape,
    urdf_name: String,
    urdf: String,
    transforms: FrameTransforms,
    recent: Vec<Intent>,
    next_recent: usize,
}

impl HandScene {
    /// The scene of the slave's hand and object.
    pub fn from_config(config: &Config) -> Result<Self> {
        let urdf = Resource::open(&config.slave.urdf).context("slave.urdf")?;
        Self::new(&urdf, config.slave.shape, config.slave.size_m, config.slave.grasp_inset_m).context("slave.urdf")
    }

    /// The scene of the hand in `urdf` holding the slave's object of
    /// `shape` and `size` (`crate::pipeline::object_model`), its reference
    /// grasp planned as the slave plans it (surface moved in by `inset`).
    pub fn new(file: &Resource, shape: Shape, size: f64, inset: f64) -> Result<Self> {
        let text = file.text()?.to_string();
        let urdf = file.origin();
        let model = Model::from_urdf_str(&text).with_context(|| format!("{urdf}: not a usable URDF"))?;
        let robot = urdf_rs::read_from_string(&text).with_context(|| format!("{urdf}: not a URDF"))?;
        let link_frame = |name: &str| -> Result<FrameId> {
            model
                .frames
                .iter()
                .position(|f| f.kind == FrameKind::Body && f.name == name)
                .with_context(|| format!("{urdf}: link {name} is not in the kinematic tree"))
        };
        let mut edges = Vec::with_capacity(robot.joints.len() + 3);
        let mut transforms = FrameTransforms::default();
        let entry = |parent: &str, child: &str| FrameTransform {
            timestamp: Stamp::default(),
            parent_frame_id: parent.to_string(),
            child_frame_id: child.to_string(),
            translation: Vec3::default(),
            rotation: Quat::default(),
        };
        for j in &robot.joints {
            edges.push(LinkEdge { parent: link_frame(&j.parent.link)?, child: link_frame(&j.child.link)? });
            transforms.transforms.push(entry(&j.parent.link, &j.child.link));
        }
        let children: std::collections::BTreeSet<&str> = robot.joints.iter().map(|j| j.child.link.as_str()).collect();
        let roots: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).filter(|l| !children.contains(l)).collect();
        let [root] = roots[..] else {
            bail!("{urdf}: expected one root link, found {roots:?}");
        };
        for frame in [OBJECT_FRAME, GOAL_ESTIMATED_FRAME, GOAL_PREDICTED_FRAME] {
            transforms.transforms.push(entry(root, frame));
        }
        let object = crate::pipeline::object_model(shape, size, inset);
        let grasp = Grasp::tripod(&model, object).with_context(|| format!("{urdf}: the slave's grasp"))?;
        let data = Data::new(&model);
        Ok(Self {
            reference: grasp.reference_pose,
            shape: crate::pipeline::object_model(shape, size, 0.0).shape,
            urdf_name: file.file_name(),
            urdf: text,
            model,
            data,
            edges,
            transforms,
            recent: Vec::with_capacity(RECENT_INTENTS),
            next_recent: 0,
        })
    }

    /// The URDF document.
    pub fn urdf(&self) -> &str {
        &self.urdf
    }

    /// The URDF's file name (the attachment's name).
    pub fn urdf_name(&self) -> String {
        self.urdf_name.clone()
    }

    /// Remembers an intent as it arrived at the slave, for the goal frames
    /// of the hand states that say they applied it.
    pub fn on_intent(&mut self, intent: &Intent) {
        if self.recent.len() < RECENT_INTENTS {
            self.recent.push(*intent);
        } else {
            self.recent[self.next_recent] = *intent;
        }
        self.next_recent = (self.next_recent + 1) % RECENT_INTENTS;
    }

    /// The intent `state` applied: the newest remembered one with its
    /// sequence number and stamp, else (a recorder started after it
    /// arrived) the newest remembered.
    fn applied(&self, state: &HandState) -> Option<&Intent> {
        let n = self.recent.len();
        let mut newest_first = (0..n).map(|k| &self.recent[(self.next_recent + n - 1 - k) % n]);
        newest_first
            .clone()
            .find(|i| i.header.seq == state.intent_seq && i.header.stamp_ns == state.intent_stamp_ns)
            .or_else(|| newest_first.next())
    }

    /// The frames at `state`: every URDF joint, the object, the goals.
    pub fn transforms(&mut self, state: &HandState) -> Result<&FrameTransforms> {
        frames_forward_kinematics(&self.model, &mut self.data, &state.q).context("hand state joints")?;
        let stamp = Stamp::from_ns(state.header.stamp_ns);
        let (theta, theta_predicted) = match self.applied(state) {
            Some(i) => (Vector3::from(i.theta), Vector3::from(i.theta_predicted)),
            None => (Vector3::zeros(), Vector3::zeros()),
        };
        let goal =
            |theta: &Vector3<f64>| Se3::new(exp_so3(theta) * self.reference.rotation, self.reference.translation);
        let object = Se3::new(
            nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                state.object.orientation[3],
                state.object.orientation[0],
                state.object.orientation[1],
                state.object.orientation[2],
            ))
            .to_rotation_matrix()
            .into_inner(),
            Vector3::from(state.object.position),
        );
        let extra = [object, goal(&theta), goal(&theta_predicted)];
        let relative =
            self.edges.iter().map(|e| self.data.omf[e.parent].inverse() * self.data.omf[e.child]).chain(extra);
        for (t, pose) in self.transforms.transforms.iter_mut().zip(relative) {
            t.timestamp = stamp;
            t.translation = Vec3 { x: pose.translation.x, y: pose.translation.y, z: pose.translation.z };
            let [x, y, z, w] = telehand_intent::quaternion_xyzw(&pose.rotation);
            t.rotation = Quat { x, y, z, w };
        }
        Ok(&self.transforms)
    }

    /// The object locked to its frame and its ghosts locked to the goals'.
    pub fn scene_update(&self, stamp_ns: u64) -> SceneUpdate {
        let entity = |frame: &str, color: Color| {
            let pose = Pose::default();
            let (mut cubes, mut spheres, mut cylinders) = (Vec::new(), Vec::new(), Vec::new());
            match self.shape {
                ObjectShape::Cube { side } => {
                    cubes.push(BoxLike { pose, size: Vec3 { x: side, y: side, z: side }, color })
                }
                ObjectShape::Sphere { radius } => {
                    let d = 2.0 * radius;
                    spheres.push(BoxLike { pose, size: Vec3 { x: d, y: d, z: d }, color })
                }
                ObjectShape::Cylinder { radius, height } => cylinders.push(Cylinder {
                    pose,
                    size: Vec3 { x: 2.0 * radius, y: 2.0 * radius, z: height },
                    bottom_scale: 1.0,
                    top_scale: 1.0,
                    color,
                }),
            }
            SceneEntity {
                timestamp: Stamp::from_ns(stamp_ns),
                frame_id: frame.to_string(),
                id: frame.to_string(),
                lifetime: Stamp::default(),
                frame_locked: true,
                metadata: vec![],
                arrows: vec![],
                cubes,
                spheres,
                cylinders,
                lines: vec![],
                triangles: vec![],
                texts: vec![],
                models: vec![],
            }
        };
        SceneUpdate {
            deletions: vec![],
            entities: vec![
                entity(OBJECT_FRAME, Color { r: 0.2, g: 0.5, b: 0.9, a: 1.0 }),
                entity(GOAL_ESTIMATED_FRAME, Color { r: 0.6, g: 0.6, b: 0.6, a: 0.25 }),
                entity(GOAL_PREDICTED_FRAME, Color { r: 0.2, g: 0.85, b: 0.3, a: 0.35 }),
            ],
        }
    }
}

fn number() -> Value {
    json!({"type": "number"})
}

fn object(title: Option<&str>, props: &[(&str, Value)]) -> Value {
    let properties: serde_json::Map<String, Value> = props.iter().map(|(k, v)| (k.to_string(), v.clone())).collect();
    let required: Vec<&str> = props.iter().map(|(k, _)| *k).collect();
    let mut o = json!({"type": "object", "properties": properties, "required": required});
    if let Some(t) = title {
        o["title"] = json!(t);
    }
    o
}

fn time(title: &str) -> Value {
    let mut t = object(
        Some(title),
        &[
            ("sec", json!({"type": "integer", "minimum": 0})),
            ("nsec", json!({"type": "integer", "minimum": 0, "maximum": 999_999_999})),
        ],
    );
    if title == "duration" {
        t["properties"]["sec"] = json!({"type": "integer"});
    }
    t
}

fn vector3() -> Value {
    object(Some("foxglove.Vector3"), &[("x", number()), ("y", number()), ("z", number())])
}

fn quaternion() -> Value {
    object(Some("foxglove.Quaternion"), &[("x", number()), ("y", number()), ("z", number()), ("w", number())])
}

fn color() -> Value {
    object(Some("foxglove.Color"), &[("r", number()), ("g", number()), ("b", number()), ("a", number())])
}

fn pose() -> Value {
    object(Some("foxglove.Pose"), &[("position", vector3()), ("orientation", quaternion())])
}

fn array_of(items: Value) -> Value {
    json!({"type": "array", "items": items})
}

/// The JSON Schema of [`FrameTransforms`] (`foxglove.FrameTransforms`).
pub fn frame_transforms_schema() -> Value {
    let transform = object(
        Some("foxglove.FrameTransform"),
        &[
            ("timestamp", time("time")),
            ("parent_frame_id", json!({"type": "string"})),
            ("child_frame_id", json!({"type": "string"})),
            ("translation", vector3()),
            ("rotation", quaternion()),
        ],
    );
    object(Some("foxglove.FrameTransforms"), &[("transforms", array_of(transform))])
}

/// The JSON Schema of [`SceneUpdate`] (`foxglove.SceneUpdate`): cubes,
/// spheres and cylinders described, the other primitive kinds any object.
pub fn scene_update_schema() -> Value {
    let boxlike = |title: &str| object(Some(title), &[("pose", pose()), ("size", vector3()), ("color", color())]);
    let cylinder = object(
        Some("foxglove.CylinderPrimitive"),
        &[
            ("pose", pose()),
            ("size", vector3()),
            ("bottom_scale", number()),
            ("top_scale", number()),
            ("color", color()),
        ],
    );
    let any = || array_of(json!({"type": "object"}));
    let entity = object(
        Some("foxglove.SceneEntity"),
        &[
            ("timestamp", time("time")),
            ("frame_id", json!({"type": "string"})),
            ("id", json!({"type": "string"})),
            ("lifetime", time("duration")),
            ("frame_locked", json!({"type": "boolean"})),
            ("metadata", any()),
            ("arrows", any()),
            ("cubes", array_of(boxlike("foxglove.CubePrimitive"))),
            ("spheres", array_of(boxlike("foxglove.SpherePrimitive"))),
            ("cylinders", array_of(cylinder)),
            ("lines", any()),
            ("triangles", any()),
            ("texts", any()),
            ("models", any()),
        ],
    );
    object(Some("foxglove.SceneUpdate"), &[("deletions", any()), ("entities", array_of(entity))])
}

/// The JSON Schema of [`RobotDescription`].
pub fn robot_description_schema() -> Value {
    object(Some("std_msgs/String"), &[("data", json!({"type": "string"}))])
}

#[cfg(test)]
mod tests {
    use super::*;
    use telehand_msgs::Header;

    fn hand_urdf() -> Resource {
        Resource::embedded(crate::config::HAND_URDF_NAME).unwrap()
    }

    fn scene() -> HandScene {
        HandScene::new(&hand_urdf(), Shape::Cube, 0.055, 0.0).unwrap()
    }

    /// Composing the recorded link transforms from the root down to a
    /// fingertip gives the kinematics' frame placement of that fingertip.
    #[test]
    fn link_transforms_compose_to_the_fingertips() {
        let mut s = scene();
        let mut state = HandState::default();
        for (k, q) in state.q.iter_mut().enumerate() {
            *q = 0.1 + 0.05 * k as f64;
        }
        state.object.orientation = [0.0, 0.0, 0.0, 1.0];
        let model = Model::from_urdf_str(hand_urdf().text().unwrap()).unwrap();
        let mut data = Data::new(&model);
        frames_forward_kinematics(&model, &mut data, &state.q).unwrap();
        let tf = s.transforms(&state).unwrap().clone();
        let pose_of = |t: &FrameTransform| {
            let r = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                t.rotation.w,
                t.rotation.x,
                t.rotation.y,
                t.rotation.z,
            ));
            Se3::new(
                r.to_rotation_matrix().into_inner(),
                Vector3::new(t.translation.x, t.translation.y, t.translation.z),
            )
        };
        for tip in ["index_tip", "middle_tip", "ring_tip", "thumb_tip"] {
            let mut frame = tip.to_string();
            let mut pose = Se3::IDENTITY;
            while let Some(t) = tf.transforms.iter().find(|t| t.child_frame_id == frame) {
                pose = pose_of(t) * pose;
                frame = t.parent_frame_id.clone();
            }
            assert_eq!(frame, "base_link");
            let want = data.omf[model.frame_id(tip).unwrap()];
            assert!((pose.translation - want.translation).norm() < 1e-12, "{tip}");
            assert!((pose.rotation - want.rotation).norm() < 1e-12, "{tip}");
        }
    }

    /// The goal frames are the applied intent's, found by its number and
    /// stamp (else the newest seen); before any, the reference grasp.
    #[test]
    fn goals_follow_the_applied_intent() {
        let mut s = scene();
        let reference = s.reference;
        let mut state = HandState { intent_seq: 4, intent_stamp_ns: 40, ..HandState::default() };
        state.object.orientation = [0.0, 0.0, 0.0, 1.0];
        let goal = |tf: &FrameTransforms, frame: &str| {
            tf.transforms.iter().find(|t| t.child_frame_id == frame).unwrap().rotation
        };
        let q0 = goal(s.transforms(&state).unwrap(), GOAL_PREDICTED_FRAME);
        let [x, y, z, w] = telehand_intent::quaternion_xyzw(&reference.rotation);
        assert!((q0.x - x).abs() + (q0.y - y).abs() + (q0.z - z).abs() + (q0.w - w).abs() < 1e-15);
        for seq in 0..10u64 {
            let mut i = Intent { header: Header { seq, stamp_ns: seq * 10 }, ..Intent::default() };
            i.theta = [0.0, 0.0, 0.01 * seq as f64];
            i.theta_predicted = [0.0, 0.0, 0.02 * seq as f64];
            s.on_intent(&i);
        }
        let tf = s.transforms(&state).unwrap().clone();
        let angle = |q: Quat| {
            let r = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z));
            let rel = r.to_rotation_matrix().into_inner() * reference.rotation.transpose();
            telehand_kinematics::spatial::log_so3(&rel)
        };
        assert!((angle(goal(&tf, GOAL_ESTIMATED_FRAME)).z - 0.04).abs() < 1e-12);
        assert!((angle(goal(&tf, GOAL_PREDICTED_FRAME)).z - 0.08).abs() < 1e-12);
        // an intent the recorder never saw (it started later): the newest it has
        let unseen = HandState { intent_seq: 4, intent_stamp_ns: 41, ..state };
        let tf = s.transforms(&unseen).unwrap().clone();
        assert!((angle(goal(&tf, GOAL_ESTIMATED_FRAME)).z - 0.09).abs() < 1e-12);
    }
}
