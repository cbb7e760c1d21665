"""The MuJoCo simulation: the scene matches the Rust model, and a short
closed loop with the Rust controller rotates a cube toward the goal."""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

import telehand as th  # noqa: E402
from telehand.sim import OBJECTS, by_key  # noqa: E402
from telehand.sim.evaluate import INSET, SIM_CONTROLLER, SOLREF, TOLERANCE, holds, run_case  # noqa: E402
from telehand.sim.loop import Simulation  # noqa: E402


def test_scene_matches_rust_model():
    sim = Simulation(by_key("O7"))
    m = sim.scene.model
    hand = sim.hand
    data = th.Data(hand)
    th.frames_forward_kinematics(hand, data, sim.q())
    for tip, sid in sim.scene.tip_sites.items():
        np.testing.assert_allclose(sim.data.site_xpos[sid], data.frame_placement(hand.frame_id(tip))[:3, 3], atol=1e-9)
    np.testing.assert_allclose(m.actuator_ctrlrange[sim.scene.act_idx, 1], hand.effort_limits)
    np.testing.assert_allclose(sim.object_pose(), sim.grasp.reference_pose, atol=1e-9)
    assert m.body_mass[sim.scene.obj_body] == pytest.approx(by_key("O7").mass)


def test_twelve_objects_have_material_values():
    assert len(OBJECTS) == 12
    for o in OBJECTS:
        assert 0.005 < o.mass < 0.2 and 0.3 <= o.friction <= 1.0


def test_closed_loop_rotates_cube_about_z():
    sim = Simulation(by_key("O7"), SIM_CONTROLLER, inset=INSET, solref=SOLREF)
    target = np.array([0.0, 0.0, 0.2])
    tr = sim.run(lambda t: target * min(1.0, max(0.0, t - 0.2)), 2.0).arrays()
    assert sim.dropped_at is None
    assert tr["error"][-1] < 0.03
    assert tr["achieved"][-1][2] == pytest.approx(0.2, abs=0.03)


@pytest.mark.parametrize("key", ["O4", "O10"])
def test_operator_driven_case_holds_the_object(key):
    r = run_case(by_key(key), "x", 2.0)
    assert not r.dropped
    assert abs(r.achieved) > 0.05  # it turned toward the operator's goal


@pytest.mark.parametrize("key", ["O6", "O8"])
def test_round_objects_follow_the_operator_through_every_hold(key):
    """A ball and a cylinder in the round-object tripod: held, and within
    the tolerance at the end of each of the operator's holds (the default
    tripod dropped both within 0.2-1.4 s)."""
    r = run_case(by_key(key), "x", 4.0)
    assert not r.dropped
    assert r.holds == 2
    assert r.worst < TOLERANCE and r.reached


def test_holds_split_a_move_and_wait_goal():
    t = np.arange(0.0, 3.0, 0.01)
    g = np.zeros((len(t), 3))
    g[:, 0] = np.clip((t - 1.0) / 0.5, 0.0, 1.0) * 0.3  # still, ramp over 0.5 s, still
    h = holds(t, g)
    assert len(h) == 2
    assert t[h[0][1]] < 1.02 and t[h[1][0]] > 1.45 and h[1][1] == len(t) - 1
