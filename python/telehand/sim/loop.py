"""The Rust controller (through the bindings) closing the loop on MuJoCo.

Each 1 ms tick: the hand's joint state and the object's pose (the paper's
camera-measured T) are read from MuJoCo, ``HandController.step`` returns
the joint torques, they are applied to the motors, and MuJoCo advances
(two 0.5 ms steps). Goals are object poses in the palm frame; `set_goal`
takes a rotation vector θ applied to the reference pose, as the daemon's
slave stage does (R_goal = exp(θ) R_ref, position kept).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

import telehand as th

from .objects import SimObject
from .scene import Scene, build_scene, object_pose, reset

#: An object whose centre is further than this from its grasp position has left the grasp.
DROP_DISTANCE = 0.03


@dataclass
class Trace:
    """What a run recorded, one row per control tick."""

    t: list[float] = field(default_factory=list)
    goal: list[np.ndarray] = field(default_factory=list)  # goal rotation vector θ (rad)
    achieved: list[np.ndarray] = field(default_factory=list)  # log(R R_ref^T) of the simulated object (rad)
    error: list[float] = field(default_factory=list)  # |log(R_goal^T R)| (rad)
    offset: list[float] = field(default_factory=list)  # object centre's distance from its grasp position (m)

    def arrays(self) -> dict[str, np.ndarray]:
        return {k: np.asarray(getattr(self, k)) for k in ("t", "goal", "achieved", "error", "offset")}


class Simulation:
    """The Allegro hand in MuJoCo holding `obj`, driven by the Rust
    controller. `controller_config`: a dict for ``HandController``;
    `grasp_spec`: a dict for ``Grasp.build`` (default: ``Grasp.tripod`` of
    the object planned `inset` m inside its surface)."""

    def __init__(
        self,
        obj: SimObject,
        controller_config: dict | None = None,
        control_dt: float = 1e-3,
        floor: bool = False,
        inset: float = 0.0,
        solref: tuple[float, float] | None = None,
        grasp_spec: dict | None = None,
    ) -> None:
        self.obj = obj
        self.hand = th.Model.from_urdf(th.ALLEGRO_URDF)
        if grasp_spec is None:
            self.grasp = th.Grasp.tripod(self.hand, obj.object_model(inset))
        else:
            self.grasp = th.Grasp.build(self.hand, grasp_spec)
        self.scene: Scene = build_scene(obj, self.hand, self.grasp, floor=floor)
        if solref is not None:
            self.scene.model.geom_solref[self.scene.obj_geom] = solref
        self.data = mujoco.MjData(self.scene.model)
        self.controller = th.HandController(self.hand, self.grasp, controller_config)
        self.control_dt = control_dt
        self.substeps = max(1, round(control_dt / self.scene.model.opt.timestep))
        self.reference = np.array(self.grasp.reference_pose)
        self.t = 0.0
        self.dropped_at: float | None = None
        reset(self.scene, self.data)

    # -- measurements ------------------------------------------------------

    def q(self) -> np.ndarray:
        return self.data.qpos[self.scene.qpos_idx].copy()

    def qd(self) -> np.ndarray:
        return self.data.qvel[self.scene.dof_idx].copy()

    def object_pose(self) -> np.ndarray:
        return object_pose(self.scene, self.data)

    def object_rotation(self) -> np.ndarray:
        """The object's rotation since the grasp, log(R R_ref^T) (rad, palm frame)."""
        p = self.object_pose()
        return th.log3(p[:3, :3] @ self.reference[:3, :3].T)

    def offset(self) -> float:
        return float(np.linalg.norm(self.object_pose()[:3, 3] - self.reference[:3, 3]))

    def goal_pose(self, theta: np.ndarray) -> np.ndarray:
        g = self.reference.copy()
        g[:3, :3] = th.exp3(np.asarray(theta, dtype=np.float64)) @ self.reference[:3, :3]
        return g

    # -- stepping ----------------------------------------------------------

    def set_goal(self, theta: np.ndarray, stamp: float | None = None) -> bool:
        """Sets the goal rotation θ (rad) received at `stamp` (default now)."""
        return self.controller.set_goal(self.goal_pose(theta), self.t if stamp is None else stamp)

    def tick(self) -> np.ndarray:
        """One control tick: measure, control, apply, simulate. Returns τ."""
        tau = self.controller.step(self.t, self.q(), self.qd(), self.object_pose())
        self.data.ctrl[self.scene.act_idx] = tau
        for _ in range(self.substeps):
            mujoco.mj_step(self.scene.model, self.data)
        self.t += self.control_dt
        if self.dropped_at is None and self.offset() > DROP_DISTANCE:
            self.dropped_at = self.t
        return tau

    def run(self, goal_fn, duration: float, trace_every: int = 10) -> Trace:
        """Runs `duration` s with the goal θ(t) = `goal_fn(t)` sent every
        tick; records every `trace_every`-th tick."""
        tr = Trace()
        n = round(duration / self.control_dt)
        for k in range(n):
            theta = np.asarray(goal_fn(self.t), dtype=np.float64)
            self.set_goal(theta)
            self.tick()
            if k % trace_every == 0 or k == n - 1:
                r = self.object_pose()[:3, :3]
                rg = th.exp3(theta) @ self.reference[:3, :3]
                tr.t.append(self.t)
                tr.goal.append(theta)
                tr.achieved.append(self.object_rotation())
                tr.error.append(float(np.linalg.norm(th.log3(rg.T @ r))))
                tr.offset.append(self.offset())
        return tr
