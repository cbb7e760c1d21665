//! URDF (through `urdf-rs`) to [`Model`].

use std::collections::HashMap;

use nalgebra::{Matrix3, Vector3};
use urdf_rs::JointType;

use crate::error::{KinematicsError, Result};
use crate::frame::{Frame, FrameKind};
use crate::joint::{Joint, JointDynamics, JointKind, JointLimits};
use crate::model::Model;
use crate::spatial::{Inertia, Se3};

/// Standard gravity, pointing down the world z axis.
pub(crate) const GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

pub(crate) fn build(text: &str, origin: &str) -> Result<Model> {
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| KinematicsError::Parse { origin: origin.to_string(), message: e.to_string() })?;
    let o = || origin.to_string();
    if robot.links.is_empty() {
        return Err(KinematicsError::Empty { origin: o() });
    }

    // Names.
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(KinematicsError::DuplicateName { origin: o(), element: "link", name: l.name.clone() });
        }
    }
    let mut joint_names: HashMap<&str, ()> = HashMap::new();
    for j in &robot.joints {
        if joint_names.insert(j.name.as_str(), ()).is_some() {
            return Err(KinematicsError::DuplicateName { origin: o(), element: "joint", name: j.name.clone() });
        }
    }

    // Per-joint validation and the tree's edges.
    let mut parent_joint_of_link: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children_of_link: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let parent = *link_index.get(j.parent.link.as_str()).ok_or_else(|| KinematicsError::MissingParent {
            origin: o(),
            joint: j.name.clone(),
            link: j.parent.link.clone(),
        })?;
        let child = *link_index.get(j.child.link.as_str()).ok_or_else(|| KinematicsError::MissingChild {
            origin: o(),
            joint: j.name.clone(),
            link: j.child.link.clone(),
        })?;
        if let Some(first) = parent_joint_of_link[child] {
            return Err(KinematicsError::MultipleParents {
                origin: o(),
                link: j.child.link.clone(),
                first: robot.joints[first].name.clone(),
                second: j.name.clone(),
            });
        }
        parent_joint_of_link[child] = Some(ji);
        children_of_link[parent].push(ji);
        validate_joint(j, origin)?;
    }
    for l in &robot.links {
        validate_inertial(l, origin)?;
    }

    // Exactly one root; every link reachable from it.
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&i| parent_joint_of_link[i].is_none()).collect();
    let root = match roots.as_slice() {
        [] => return Err(KinematicsError::Cycle { origin: o(), link: robot.links[0].name.clone() }),
        [r] => *r,
        [a, b, ..] => {
            return Err(KinematicsError::MultipleRoots {
                origin: o(),
                first: robot.links[*a].name.clone(),
                second: robot.links[*b].name.clone(),
            });
        }
    };

    let mut model = Model {
        name: robot.name.clone(),
        joints: vec![Joint {
            name: "universe".into(),
            kind: JointKind::Universe,
            parent: 0,
            placement: Se3::IDENTITY,
            idx_v: 0,
            limits: JointLimits::NONE,
            dynamics: JointDynamics::default(),
            child_link: robot.links[root].name.clone(),
        }],
        inertias: vec![Inertia::ZERO],
        frames: Vec::new(),
        gravity: GRAVITY,
        nq: 0,
        nv: 0,
        supports: vec![Vec::new()],
        origin: origin.to_string(),
    };

    // Depth-first walk from the root, children in file order (a tree: each
    // link has at most one parent joint, so the walk terminates).
    let mut visited = vec![false; robot.links.len()];
    let walk = Walk { robot: &robot, link_index: &link_index, children_of_link: &children_of_link };
    walk.visit(&mut model, &mut visited, root, 0, Se3::IDENTITY);
    if let Some(i) = visited.iter().position(|v| !v) {
        return Err(KinematicsError::Cycle { origin: o(), link: robot.links[i].name.clone() });
    }
    model.nq = model.joints.len() - 1;
    model.nv = model.nq;
    Ok(model)
}

struct Walk<'a> {
    robot: &'a urdf_rs::Robot,
    link_index: &'a HashMap<&'a str, usize>,
    children_of_link: &'a [Vec<usize>],
}

impl Walk<'_> {
    /// Adds `link`, which moves with `joint` at `pose` in that joint's frame,
    /// and everything below it.
    fn visit(&self, model: &mut Model, visited: &mut [bool], link: usize, joint: usize, pose: Se3) {
        visited[link] = true;
        let l = &self.robot.links[link];
        model.frames.push(Frame { name: l.name.clone(), kind: FrameKind::Body, parent_joint: joint, placement: pose });
        model.inertias[joint] += pose.act_inertia(&link_inertia(l));
        for &ji in &self.children_of_link[link] {
            let j = &self.robot.joints[ji];
            let child = self.link_index[j.child.link.as_str()];
            let placement = pose * Se3::from_xyz_rpy(*j.origin.xyz, *j.origin.rpy);
            let axis = Vector3::from(*j.axis.xyz).normalize();
            let (kind, limits) = match j.joint_type {
                JointType::Fixed => {
                    model.frames.push(Frame {
                        name: j.name.clone(),
                        kind: FrameKind::FixedJoint,
                        parent_joint: joint,
                        placement,
                    });
                    self.visit(model, visited, child, joint, placement);
                    continue;
                }
                JointType::Prismatic => (JointKind::Prismatic { axis }, limits_of(j)),
                JointType::Continuous => (
                    JointKind::Revolute { axis },
                    JointLimits { lower: f64::NEG_INFINITY, upper: f64::INFINITY, ..limits_of(j) },
                ),
                // Revolute; the unsupported types were rejected in validation.
                _ => (JointKind::Revolute { axis }, limits_of(j)),
            };
            let id = model.joints.len();
            model.joints.push(Joint {
                name: j.name.clone(),
                kind,
                parent: joint,
                placement,
                idx_v: id - 1,
                limits,
                dynamics: dynamics_of(j),
                child_link: j.child.link.clone(),
            });
            model.inertias.push(Inertia::ZERO);
            let mut support = model.supports[joint].clone();
            support.push(id);
            model.supports.push(support);
            model.frames.push(Frame {
                name: j.name.clone(),
                kind: FrameKind::Joint,
                parent_joint: id,
                placement: Se3::IDENTITY,
            });
            self.visit(model, visited, child, id, Se3::IDENTITY);
        }
    }
}

fn validate_joint(j: &urdf_rs::Joint, origin: &str) -> Result<()> {
    let o = || origin.to_string();
    let non_finite = |field| KinematicsError::NonFinite { origin: o(), element: "joint", name: j.name.clone(), field };
    if !j.origin.xyz.iter().all(|x| x.is_finite()) {
        return Err(non_finite("origin xyz"));
    }
    if !j.origin.rpy.iter().all(|x| x.is_finite()) {
        return Err(non_finite("origin rpy"));
    }
    let kind = match j.joint_type {
        JointType::Fixed => return Ok(()),
        JointType::Revolute => "revolute",
        JointType::Continuous => "continuous",
        JointType::Prismatic => "prismatic",
        JointType::Floating | JointType::Planar | JointType::Spherical => {
            return Err(KinematicsError::UnsupportedJointType {
                origin: o(),
                joint: j.name.clone(),
                kind: format!("{:?}", j.joint_type).to_lowercase(),
            });
        }
    };
    if !j.axis.xyz.iter().all(|x| x.is_finite()) {
        return Err(non_finite("axis xyz"));
    }
    if Vector3::from(*j.axis.xyz).norm() < 1e-12 {
        return Err(KinematicsError::ZeroAxis { origin: o(), joint: j.name.clone() });
    }
    let l = &j.limit;
    // urdf-rs fills a missing <limit> with zeros; URDF requires one on
    // revolute and prismatic joints.
    let missing = *l == urdf_rs::JointLimit::default();
    if missing && kind != "continuous" {
        return Err(KinematicsError::MissingLimits { origin: o(), joint: j.name.clone(), kind });
    }
    let invalid = |problem: String| KinematicsError::InvalidLimits { origin: o(), joint: j.name.clone(), problem };
    if l.lower.is_nan() || l.upper.is_nan() || l.effort.is_nan() || l.velocity.is_nan() {
        return Err(non_finite("limit"));
    }
    if kind != "continuous" && l.lower > l.upper {
        return Err(invalid(format!("lower {} is above upper {}", l.lower, l.upper)));
    }
    if l.effort < 0.0 {
        return Err(invalid(format!("effort {} is negative", l.effort)));
    }
    if l.velocity < 0.0 {
        return Err(invalid(format!("velocity {} is negative", l.velocity)));
    }
    Ok(())
}

fn validate_inertial(l: &urdf_rs::Link, origin: &str) -> Result<()> {
    let i = &l.inertial;
    let vals = [i.mass.value, i.inertia.ixx, i.inertia.ixy, i.inertia.ixz, i.inertia.iyy, i.inertia.iyz, i.inertia.izz];
    let pose_ok = i.origin.xyz.iter().chain(i.origin.rpy.iter()).all(|x| x.is_finite());
    if !pose_ok || !vals.iter().all(|x| x.is_finite()) {
        return Err(KinematicsError::NonFinite {
            origin: origin.to_string(),
            element: "link",
            name: l.name.clone(),
            field: "inertial",
        });
    }
    let bad =
        |problem: String| KinematicsError::InvalidInertia { origin: origin.to_string(), link: l.name.clone(), problem };
    if i.mass.value < 0.0 {
        return Err(bad(format!("mass {} is negative", i.mass.value)));
    }
    let m = inertia_matrix(l);
    let eig = m.symmetric_eigenvalues();
    if eig.iter().any(|&e| e < -1e-12 * (1.0 + m.norm())) {
        return Err(bad(format!("inertia tensor is not positive semi-definite (eigenvalues {:?})", eig.as_slice())));
    }
    Ok(())
}

fn inertia_matrix(l: &urdf_rs::Link) -> Matrix3<f64> {
    let t = &l.inertial.inertia;
    Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz)
}

/// The link's inertia about the link frame's origin.
fn link_inertia(l: &urdf_rs::Link) -> Inertia {
    let pose = Se3::from_xyz_rpy(*l.inertial.origin.xyz, *l.inertial.origin.rpy);
    let at_com = Inertia::from_com(l.inertial.mass.value, Vector3::zeros(), inertia_matrix(l));
    pose.act_inertia(&at_com)
}

fn limits_of(j: &urdf_rs::Joint) -> JointLimits {
    JointLimits { lower: j.limit.lower, upper: j.limit.upper, effort: j.limit.effort, velocity: j.limit.velocity }
}

fn dynamics_of(j: &urdf_rs::Joint) -> JointDynamics {
    j.dynamics.as_ref().map(|d| JointDynamics { damping: d.damping, friction: d.friction }).unwrap_or_default()
}
