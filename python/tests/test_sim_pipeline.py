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
    # The goal the robot applied lags the estimated intent by the link; the
    # object ends up near the intent (RMS over the run, rad).
    assert s["tracking_rms_rad"] < 0.15
    assert np.abs(r.estimated).max() > 0.02  # the operator moved


def test_deterministic_and_prediction_beats_holding():
    a = teleoperate("O4", "z", duration=2.0, predictor="attention-cnn", seed=5)
    b = teleoperate("O4", "z", duration=2.0, predictor="attention-cnn", seed=5)
    assert np.array_equal(a.achieved, b.achieved)
    hold = teleoperate("O4", "z", duration=2.0, predictor="hold", seed=5)
    assert a.summary["prediction_rms_rad"] < hold.summary["prediction_rms_rad"]
