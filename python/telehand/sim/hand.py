"""The MuJoCo hand as the slave's external plant, driven by joint torques:
what ``python -m telehand.sim.plant`` runs behind iceoryx2 for the daemon,
and what ``telehand.sim.pipeline.teleoperate`` steps beside teleopd's own
stages in one process (``telehand.Lockstep``). It holds the slave's object
(``[slave] shape``, ``size_m``; 50 g plastic) in the grasp the slave plans
(``[slave] grasp``: the controller's tripod, or by shape), applies the latest torques
(zero-order hold) and reports what the slave measures.
"""

from __future__ import annotations

import mujoco
import numpy as np

import telehand as th

from .loop import DROP_DISTANCE, Simulation
from .objects import SimObject
from .scene import TIPS

def slave_object(shape: str, size: float, inset: float = 0.0) -> tuple[SimObject, th.ObjectModel]:
    """The slave's object (crates/teleopd `object_model`): a cube of side
    `size`, or a cylinder (radius size/2, height size) or sphere (radius
    size/2), 50 g, plastic friction. Returns the MuJoCo object (true size)
    and the controller's model, its surface moved in by `inset` as the
    slave plans its grasp on it (`slave.grasp_inset_m`)."""
    mass = 0.05
    friction = th.ObjectModel.friction_for("plastic")
    if shape == "cylinder":
        model = th.ObjectModel("cylinder", mass, friction, radius=size / 2 - inset, height=size - 2 * inset)
        obj = SimObject("slave", "slave's cylinder", "cylinder", "plastic", "abs", size / 2, height=size)
    elif shape == "sphere":
        model = th.ObjectModel("sphere", mass, friction, radius=size / 2 - inset)
        obj = SimObject("slave", "slave's sphere", "sphere", "plastic", "abs", size / 2)
    else:
        model = th.ObjectModel("cube", mass, friction, side=size - 2 * inset)
        obj = SimObject("slave", "slave's cube", "cube", "plastic", "abs", size)
    return obj, model


class TorqueHand:
    """The MuJoCo hand driven by torques from outside, holding the slave's
    object of `shape` and `size` (50 g, plastic) in the grasp the slave
    plans on it (`inset` m inside the surface). `start_q`: these URDF
    joints start at these angles instead of the grasp's (a real hand as it
    was left). `grasp`: the slave's `slave.grasp`, "tripod" (every shape)
    or "by-shape" (the grasp planned for the shape, `Grasp.for_shape_spec`)."""

    def __init__(
        self,
        shape: str,
        size: float,
        inset: float = 0.0,
        start_q: dict[str, float] | None = None,
        grasp: str = "tripod",
    ) -> None:
        if grasp not in ("tripod", "by-shape"):
            raise ValueError(f"slave.grasp: must be \"tripod\" or \"by-shape\", got {grasp!r}")
        obj, model = slave_object(shape, size, inset)
        spec = th.Grasp.for_shape_spec(model) if grasp == "by-shape" else th.Grasp.tripod_spec(model)
        self.sim = Simulation(obj, grasp_spec=spec, solref=(0.002, 1.0))
        m = self.sim.scene.model
        b = self.sim.scene.obj_body
        m.body_inertia[b] *= model.mass / m.body_mass[b]  # the slave's 50 g, same shape of inertia
        m.body_mass[b] = model.mass
        self.tau = np.zeros(th.HAND_JOINTS)
        if start_q:
            names = [m.joint(int(m.dof_jntid[d])).name for d in self.sim.scene.dof_idx]
            for name, value in start_q.items():
                if name not in names:
                    raise ValueError(f"--start-q: no joint {name!r} (the hand's: {', '.join(names)})")
                self.sim.data.qpos[self.sim.scene.qpos_idx[names.index(name)]] = value
            mujoco.mj_forward(m, self.sim.data)

    def apply(self, tau: np.ndarray) -> bool:
        """Holds `tau` (16 joint torques, N m) from now on; refuses (False)
        torques that are not finite."""
        tau = np.asarray(tau, dtype=np.float64)
        if tau.shape != (th.HAND_JOINTS,) or not np.all(np.isfinite(tau)):
            return False
        self.tau = tau.copy()
        return True

    def step(self, dt: float) -> None:
        """`dt` s of simulation under the held torques; notes when the
        object leaves the grasp (`sim.dropped_at`)."""
        s = self.sim
        s.data.ctrl[s.scene.act_idx] = self.tau
        for _ in range(max(1, round(dt / s.scene.model.opt.timestep))):
            mujoco.mj_step(s.scene.model, s.data)
        s.t += dt
        if s.dropped_at is None and s.offset() > DROP_DISTANCE:
            s.dropped_at = s.t

    def measurement(self) -> dict[str, np.ndarray]:
        """What the slave measures (a ``HandState``'s fields): joint
        positions, velocities and applied torques, the object's position
        and orientation (quaternion x, y, z, w) in the palm frame, its
        rotation since the grasp, and the fingertips' normal forces."""
        s = self.sim
        pose = s.object_pose()
        wxyz = np.zeros(4)
        mujoco.mju_mat2Quat(wxyz, np.ascontiguousarray(pose[:3, :3]).ravel())
        return {
            "q": s.q(),
            "qd": s.qd(),
            "tau": s.data.actuator_force[s.scene.act_idx].copy(),
            "position": pose[:3, 3].copy(),
            "orientation": np.array([wxyz[1], wxyz[2], wxyz[3], wxyz[0]]),
            "object_rotation": s.object_rotation(),
            "contact_normal_n": np.array(self.contact_normal_forces()),
        }

    def contact_normal_forces(self) -> list[float]:
        """The normal force (N) of the object on each fingertip (the distal
        links the tip sites sit on), index, middle, ring, thumb: MuJoCo's
        contact forces between those bodies and the object, summed."""
        s = self.sim
        m, d, obj = s.scene.model, s.data, s.scene.obj_geom
        bodies = [int(m.site_bodyid[s.scene.tip_sites[t]]) for t in TIPS]
        out = [0.0] * len(bodies)
        f6 = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            if obj not in (c.geom1, c.geom2):
                continue
            body = int(m.geom_bodyid[c.geom2 if c.geom1 == obj else c.geom1])
            if body in bodies:
                mujoco.mj_contactForce(m, d, i, f6)  # contact frame: f6[0] along the normal
                out[bodies.index(body)] += max(0.0, float(f6[0]))
        return out
