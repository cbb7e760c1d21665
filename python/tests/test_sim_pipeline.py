"""The one-call teleoperation loop on MuJoCo: operator -> estimator ->
predictor -> emulated 5g link -> Rust controller -> simulated hand.

The object must reach the operator's goal, not merely move: while the
operator holds a rotation (away from zero), the object's rotation is within
`evaluate.TOLERANCE` (0.05 rad) of the intent the robot was sent. docs/sim-objects.md shows
which object × axis pairs do: O4 about x does, O4 about z does not (its
test is an expected failure that turns into a failure once it does).
"""

import numpy as np
import pytest

pytest.importorskip("mujoco")

from telehand.sim.evaluate import TOLERANCE, holds  # noqa: E402
from telehand.sim.pipeline import teleoperate  # noqa: E402


class GoalNotReached(Exception):
    """The object did not reach the operator's held goal."""


def held_goals(r, k):
    """Per hold of the operator's true rotation turned > 0.1 rad about axis
    `k` (it stays within 10 mrad for 0.3 s or more; the estimated intent is
    too noisy to find holds in): over the hold's second half, the mean
    intent about k, the mean object rotation about k, and the mean of
    |object - intent| (all three axes)."""
    out = []
    for a, b in holds(r.t, r.truth):
        if abs(r.truth[a, k]) > 0.1:
            h = slice((a + b) // 2, b + 1)
            err = np.linalg.norm(r.achieved[h] - r.estimated[h], axis=1).mean()
            out.append((float(r.estimated[h, k].mean()), float(r.achieved[h, k].mean()), float(err)))
    return out


def check_link(r):
    s = r.summary
    assert not s["dropped"]
    stats = s["link_stats"]
    assert stats["delivered"] >= 0.95 * stats["sent"]
    assert 15.0 < stats["delay_mean_ms"] < 25.0  # the 5g profile's one-way 20 ms


def test_teleoperation_over_5g_turns_the_cube_to_the_goal():
    r = teleoperate("O4", "x", duration=4.0, predictor="attention-cnn", link="5g", seed=3)
    check_link(r)
    ends = held_goals(r, 0)
    assert len(ends) >= 1, "the operator held no rotation about x"
    for goal, achieved, err in ends:
        # the object turned with the goal and reached it
        assert abs(achieved - goal) < TOLERANCE and err < TOLERANCE, (goal, achieved, err)


@pytest.mark.xfail(
    raises=GoalNotReached,
    strict=True,
    reason="O4 about z does not reach its goal in MuJoCo (docs/sim-objects.md: 0.04 of 0.29 rad; here about 0.1)",
)
def test_teleoperation_over_5g_turns_the_cube_to_the_goal_about_z():
    r = teleoperate("O4", "z", duration=4.0, predictor="attention-cnn", link="5g", seed=3)
    check_link(r)
    ends = held_goals(r, 2)
    assert len(ends) >= 1, "the operator held no rotation about z"
    for goal, achieved, err in ends:
        if abs(achieved - goal) >= TOLERANCE or err >= TOLERANCE:
            raise GoalNotReached(f"intent {goal:+.3f} rad, object {achieved:+.3f} rad, error {err:.3f} rad")


def test_deterministic_and_prediction_beats_holding():
    a = teleoperate("O4", "z", duration=2.0, predictor="attention-cnn", seed=5)
    b = teleoperate("O4", "z", duration=2.0, predictor="attention-cnn", seed=5)
    assert np.array_equal(a.achieved, b.achieved)
    hold = teleoperate("O4", "z", duration=2.0, predictor="hold", seed=5)
    assert a.summary["prediction_rms_rad"] < hold.summary["prediction_rms_rad"]
