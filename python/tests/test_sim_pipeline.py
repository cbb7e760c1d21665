"""The one-call teleoperation loop on MuJoCo: operator -> estimator ->
predictor -> emulated 5g link -> Rust controller -> simulated hand."""

import numpy as np
import pytest

pytest.importorskip("mujoco")

from telehand.sim.pipeline import teleoperate  # noqa: E402


def test_teleoperation_over_5g_holds_the_cube_and_follows():
    r = teleoperate("O4", "z", duration=2.0, predictor="attention-cnn", link="5g", seed=3)
    s = r.summary
    assert not s["dropped"]
    stats = s["link_stats"]
    assert stats["delivered"] >= 0.95 * stats["sent"]
    assert 15.0 < stats["delay_mean_ms"] < 25.0  # the 5g profile's one-way 20 ms
    # The glove estimator reports the operator's rotation (the paper's
    # reached 0.02 rad here); the goal the robot applied lags it by the link
    # and the object stays within 0.2 rad of it (RMS over the run; the
    # MuJoCo hand's gain over 2 s is low: docs/fidelity-mujoco.md).
    assert np.abs(r.estimated[:, 2]).max() > 0.1
    assert s["tracking_rms_rad"] < 0.2


def test_deterministic_and_prediction_beats_holding():
    a = teleoperate("O4", "z", duration=2.0, predictor="attention-cnn", seed=5)
    b = teleoperate("O4", "z", duration=2.0, predictor="attention-cnn", seed=5)
    assert np.array_equal(a.achieved, b.achieved)
    hold = teleoperate("O4", "z", duration=2.0, predictor="hold", seed=5)
    assert a.summary["prediction_rms_rad"] < hold.summary["prediction_rms_rad"]
