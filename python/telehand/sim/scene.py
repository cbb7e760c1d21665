"""The MuJoCo scene: the Allegro hand from urdf/allegro_hand_right.urdf
(fixed base, the world frame is the palm frame `base_link`, gravity -z as
in the controller's model), fingertip sites, one torque motor per joint
limited to the URDF effort, and a free-jointed object starting in the
controller's tripod grasp.

MuJoCo's URDF import fuses the massless fixed-joint tip links into the
distal links, so their frames vanish; the fingertip sites are added here at
the tip joints' origins read from the URDF (the fingertip spheres' centres).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import mujoco
import numpy as np

import telehand as th

from .objects import SimObject

TIPS = ("index_tip", "middle_tip", "ring_tip", "thumb_tip")

#: Simulation defaults: 0.5 ms steps (two per 1 kHz control tick),
#: elliptic friction cones with impratio 10 (less creep at grasp contacts),
#: torsional friction at the fingertip contacts (condim 4).
TIMESTEP = 5e-4
HAND_FRICTION = (0.1, 0.002, 0.0001)
TORSION = 0.003
ROLLING = 0.0001


def _tip_offsets(urdf: str) -> dict[str, tuple[str, np.ndarray]]:
    """The parent link and origin (m) of each fixed tip joint of the URDF."""
    root = ET.parse(urdf).getroot()
    out: dict[str, tuple[str, np.ndarray]] = {}
    for j in root.findall("joint"):
        child = j.find("child").get("link")  # type: ignore[union-attr]
        if child in TIPS:
            parent = j.find("parent").get("link")  # type: ignore[union-attr]
            o = j.find("origin")
            xyz = np.array([float(x) for x in (o.get("xyz") if o is not None else "0 0 0").split()])  # type: ignore[union-attr]
            out[str(child)] = (str(parent), xyz)
    return out


def _quat_from_matrix(r: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(r, dtype=np.float64).ravel())
    return q


@dataclass
class Scene:
    """A compiled scene and the index maps between MuJoCo and the Rust model."""

    model: mujoco.MjModel
    spec: mujoco.MjSpec
    qpos_idx: np.ndarray  # hand joint k (Rust order) -> qpos address
    dof_idx: np.ndarray  # hand joint k -> dof address
    act_idx: np.ndarray  # hand joint k -> actuator index
    obj_qpos: int  # address of the object's free joint (7 values: pos, quat wxyz)
    obj_dof: int
    obj_body: int
    obj_geom: int
    tip_sites: dict[str, int]
    object: SimObject
    reference_pose: np.ndarray
    q_ref: np.ndarray


def build_scene(
    obj: SimObject,
    hand: th.Model,
    grasp: th.Grasp,
    urdf: str = th.ALLEGRO_URDF,
    timestep: float = TIMESTEP,
    floor: bool = False,
) -> Scene:
    """The hand holding `obj` at `grasp` (from ``Grasp.tripod``)."""
    spec = mujoco.MjSpec.from_file(urdf)
    spec.modelname = f"allegro_{obj.key}"
    spec.option.timestep = timestep
    spec.option.gravity = hand.gravity
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.iterations = 50
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480

    bodies = {b.name: b for b in spec.bodies}
    for g in spec.geoms:
        g.friction = HAND_FRICTION
        g.condim = 4
        g.rgba = (0.25, 0.25, 0.28, 1.0)
        # no self-collision (the URDF's link boxes overlap at the joints);
        # the hand touches the object only
        g.contype = 1
        g.conaffinity = 0
    # fingertip sites at the (fused) tip links' origins
    for tip, (parent, xyz) in _tip_offsets(urdf).items():
        b = bodies[parent]
        b.add_site(name=tip, pos=xyz, size=(0.004, 0, 0), rgba=(1, 0.3, 0.1, 1))
    # torque motors with the URDF effort limits
    effort = hand.effort_limits
    for k, name in enumerate(hand.joint_names):
        a = spec.add_actuator()
        a.name = f"motor_{name}"
        a.target = name
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        a.set_to_motor()
        a.ctrllimited = True
        a.ctrlrange = (-effort[k], effort[k])
        a.forcelimited = True
        a.forcerange = (-effort[k], effort[k])

    # the object, free, at the grasp's reference pose
    pose = grasp.reference_pose
    body = spec.worldbody.add_body(name="object", pos=pose[:3, 3], quat=_quat_from_matrix(pose[:3, :3]))
    body.add_freejoint(name="object_free")
    mass, inertia = obj.mass_inertia()
    body.mass = mass
    body.inertia = inertia
    body.explicitinertial = True
    g = body.add_geom(name="object_geom")
    if obj.shape == "cube":
        g.type = mujoco.mjtGeom.mjGEOM_BOX
        g.size = (obj.size / 2,) * 3
    elif obj.shape == "sphere":
        g.type = mujoco.mjtGeom.mjGEOM_SPHERE
        g.size = (obj.size, 0, 0)
    else:
        g.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        g.size = (obj.size, obj.height / 2, 0)
    g.friction = (obj.friction, TORSION, ROLLING)
    g.condim = 4
    g.contype = 1
    g.conaffinity = 1
    g.mass = 0.0  # inertia is explicit on the body
    g.density = 0.0
    colours = {"metal": (0.7, 0.72, 0.75, 1), "plastic": (0.2, 0.5, 0.9, 1), "wood": (0.7, 0.5, 0.3, 1),
               "cardboard": (0.8, 0.7, 0.5, 1), "rubber": (0.85, 0.2, 0.2, 1)}
    g.rgba = colours.get(obj.material, (0.5, 0.5, 0.5, 1))
    if floor:
        f = spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=(0.3, 0.3, 0.01), pos=(0, 0, -0.15))
        f.rgba = (0.9, 0.9, 0.9, 1)
    spec.worldbody.add_light(pos=(0.4, 0.0, 0.4), dir=(-1, 0, -1))
    spec.worldbody.add_camera(name="side", pos=(0.45, -0.35, 0.12), xyaxes=(0.6, 0.8, 0, -0.15, 0.11, 0.98))

    m = spec.compile()
    names = hand.joint_names
    qpos_idx = np.array([m.jnt_qposadr[m.joint(n).id] for n in names])
    dof_idx = np.array([m.jnt_dofadr[m.joint(n).id] for n in names])
    act_idx = np.array([m.actuator(f"motor_{n}").id for n in names])
    fj = m.joint("object_free").id
    return Scene(
        model=m,
        spec=spec,
        qpos_idx=qpos_idx,
        dof_idx=dof_idx,
        act_idx=act_idx,
        obj_qpos=int(m.jnt_qposadr[fj]),
        obj_dof=int(m.jnt_dofadr[fj]),
        obj_body=m.body("object").id,
        obj_geom=m.geom("object_geom").id,
        tip_sites={t: m.site(t).id for t in TIPS},
        object=obj,
        reference_pose=np.array(pose),
        q_ref=np.array(grasp.q_ref),
    )


def object_pose(scene: Scene, data: mujoco.MjData) -> np.ndarray:
    """The object's pose (4x4, palm frame) from the simulation: the paper's
    camera-measured T."""
    a = scene.obj_qpos
    t = np.eye(4)
    r = np.zeros(9)
    mujoco.mju_quat2Mat(r, data.qpos[a + 3 : a + 7])
    t[:3, :3] = r.reshape(3, 3)
    t[:3, 3] = data.qpos[a : a + 3]
    return t


def reset(scene: Scene, data: mujoco.MjData) -> None:
    """Hand at q_ref, object at the grasp's reference pose, at rest."""
    mujoco.mj_resetData(scene.model, data)
    data.qpos[scene.qpos_idx] = scene.q_ref
    a = scene.obj_qpos
    data.qpos[a : a + 3] = scene.reference_pose[:3, 3]
    data.qpos[a + 3 : a + 7] = _quat_from_matrix(scene.reference_pose[:3, :3])
    mujoco.mj_forward(scene.model, data)
