"""The one-call teleoperation loop on MuJoCo through teleopd's own stages:
operator -> the daemon's master (estimator, predictor) -> its emulated 5g
link -> its slave (the Rust controller) -> the simulated hand.

The object must reach the operator's goal, not merely move: while the
operator holds a rotation (away from zero), the object's rotation is within
`evaluate.TOLERANCE` (0.05 rad) of the intent the robot was sent
(docs/fidelity-mujoco.md: every object about every axis, through this
loop).
"""

import math
import os
import tomllib

import numpy as np
import pytest

pytest.importorskip("mujoco")

import telehand as th  # noqa: E402
from telehand.sim.evaluate import TOLERANCE, holds  # noqa: E402
from telehand.sim.objects import by_key  # noqa: E402
from telehand.sim.pipeline import MUJOCO_CONFIG, operator_seed, pipeline_config, teleoperate  # noqa: E402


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
    # The daemon's master scores the same: its tracking error is the hand
    # states it got back over the link against its intents at their instants.
    assert abs(s["daemon"]["tracking_rms_rad"] - s["tracking_rms_rad"]) < 0.02


def test_teleoperation_over_5g_turns_the_cube_to_the_goal():
    r = teleoperate("O4", "x", duration=4.0, predictor="attention-cnn", link="5g", seed=3)
    check_link(r)
    ends = held_goals(r, 0)
    assert len(ends) >= 1, "the operator held no rotation about x"
    for goal, achieved, err in ends:
        # the object turned with the goal and reached it
        assert abs(achieved - goal) < TOLERANCE and err < TOLERANCE, (goal, achieved, err)


def test_teleoperation_over_5g_turns_the_cube_to_the_goal_about_z():
    # About z the thumb opposes index and middle along the turn's axis: only
    # their sideways pushes, at their lever about z, turn the cube against
    # the contacts' torsional friction. The by-shape grasp spreads them wide
    # for it; with the default's narrow spread the cube stayed about 0.1 of
    # 0.29 rad short (docs/sim-objects.md of before).
    r = teleoperate("O4", "z", duration=4.0, predictor="attention-cnn", link="5g", seed=3)
    check_link(r)
    ends = held_goals(r, 2)
    assert len(ends) >= 1, "the operator held no rotation about z"
    for goal, achieved, err in ends:
        assert abs(achieved - goal) < TOLERANCE and err < TOLERANCE, (goal, achieved, err)


def test_the_cube_follows_the_operator_about_z_with_slip_compensation():
    # Soft fingertips slip and yield: MuJoCo's cube about z turns by about
    # half of each commanded rotation, so with the feedforward alone it
    # trailed the operator by 96-195 ms (eta 4 closes the rest slowly).
    # Slip compensation measures that share and divides the command by it.
    # Scored against the operator's true rotation with the fit of
    # docs/fidelity.md (o(t) = k u(t - L) + c).
    from telehand.sim.fidelity import fit_gain_lag

    r = teleoperate("O4", "z", duration=6.0, predictor="attention-cnn", link="5g", seed=5)
    assert not r.summary["dropped"]
    k, lag_ms = fit_gain_lag(r.t, r.truth[:, 2], r.t, r.achieved[:, 2])
    assert 0.85 <= k <= 1.15 and lag_ms <= 80, (k, lag_ms)
    with open(MUJOCO_CONFIG, "rb") as f:
        rr = tomllib.load(f)["slave"]["controller"]["resolved_rate"]
    assert rr["slip_compensation_s"] > 0


def test_the_daemon_configuration_is_the_embedded_default_under_the_layers():
    # Keys the MuJoCo layer sets come from it; the others from
    # config/teleopd.toml (the embedded default), both read here by tomllib.
    with open(MUJOCO_CONFIG, "rb") as f:
        layer = tomllib.load(f)["slave"]["controller"]["resolved_rate"]
    with open(MUJOCO_CONFIG.parent / "teleopd.toml", "rb") as f:
        base = tomllib.load(f)["slave"]["controller"]["resolved_rate"]
    rr = th.daemon_config([(str(MUJOCO_CONFIG), MUJOCO_CONFIG.read_text())])["slave"]["controller"]["resolved_rate"]
    assert (rr["eta"], rr["slip_speed_headroom"]) == (layer["eta"], layer["slip_speed_headroom"])
    assert "lambda_max" not in layer and rr["lambda_max"] == base["lambda_max"]
    with pytest.raises(th.StageError, match="bad.toml"):
        th.daemon_config([("bad.toml", "[slave.controller.resolved_rate]\nslip_speed_headroom = 0.5")])


def test_the_60_mm_cylinder_stays_in_the_grasp_about_y():
    # A cylinder as long as wide lies along the fingers. 8 mm nearer the
    # palm than a ball, at the resolved rate's eta 5 the index left the
    # 60 mm one about y at 0.15-0.2 rad, on the ideal link with hold, and
    # it pivoted on the two contacts left until it fell (1.7 s into this
    # run); 16 mm nearer (ALONG_CYLINDER_PALM_SHIFT) it stays and reaches
    # each of the operator's holds.
    from telehand.sim.fidelity import run_seed
    from telehand.sim.objects import OBJECTS

    seed = run_seed([o.key for o in OBJECTS], "O12", "y")  # the run of docs/fidelity-mujoco-ideal-hold.md
    r = teleoperate("O12", "y", duration=8.0, predictor="hold", link="ideal", seed=seed)
    assert not r.summary["dropped"]
    ends = held_goals(r, 1)
    assert len(ends) >= 3, "the operator held no rotation about y"
    for goal, achieved, err in ends:
        assert abs(achieved - goal) < TOLERANCE and err < TOLERANCE, (goal, achieved, err)


def test_the_45_mm_cube_keeps_up_about_z():
    # About z a cube realises about 0.6 of each command, which slip
    # compensation divides by. With the speed cap on the divided command
    # (slip_speed_headroom = 1) it turns at no more than 1.4 rad/s (the
    # 99th percentile of its rate over 50 ms on this run), short of the
    # 2 rad/s cap, and trails the operator's turns as it catches up. Capped
    # before the division, with the fingers allowed 1.5 times the cap, it
    # turns at up to 1.85 rad/s and trails the operator's true rotation by
    # at most the 15 ms after its first second (the shift that best
    # aligns them, found here by brute force; -1 ms here).
    from telehand.sim.fidelity import run_seed
    from telehand.sim.objects import OBJECTS

    seed = run_seed([o.key for o in OBJECTS], "O4", "z")  # the run of docs/fidelity-mujoco.md
    r = teleoperate("O4", "z", duration=8.0, seed=seed)
    assert not r.summary["dropped"]
    t, truth, obj = r.t, r.truth[:, 2], r.achieved[:, 2]
    m = t > 1.0
    shifts = np.arange(-0.1, 0.2001, 0.001)
    rms = [np.sqrt(np.mean((np.interp(t[m] - s, t, truth) - obj[m]) ** 2)) for s in shifts]
    lag = shifts[int(np.argmin(rms))]
    assert np.ptp(truth) > 0.3, "the operator hardly turned"
    assert lag <= 0.015, f"the cube trails the operator by {1000 * lag:.0f} ms"
    k = 5  # 50 ms
    rate = np.abs(obj[k:] - obj[:-k]) / (t[k:] - t[:-k])
    assert np.percentile(rate, 99) > 1.6, f"the cube turned at {np.percentile(rate, 99):.2f} rad/s at most (p99)"


def test_a_ball_turned_as_fast_as_a_cube_rolls_out_of_the_grasp(tmp_path, monkeypatch):
    # The fast operator's turns peak at 2.2 rad/s nominally and at up to 2.8
    # on these runs, past a 2 rad/s cap, so config/teleopd-mujoco.toml caps the
    # object's speed at 3 rad/s. A ball has no face for the fingertips to
    # push: at 3 rad/s the 50 mm solid ball about y rolls out between them
    # and falls; at its own cap of 2 rad/s (sphere_max_angular_speed) it
    # stays and reaches every hold (docs/fidelity-notes.md, stop 45).
    from telehand.sim import pipeline
    from telehand.sim.fidelity import run_seed
    from telehand.sim.objects import OBJECTS

    seed = run_seed([o.key for o in OBJECTS], "O6", "y")  # the run of docs/fidelity-mujoco.md
    with open(MUJOCO_CONFIG, "rb") as f:
        rr = tomllib.load(f)["slave"]["controller"]["resolved_rate"]
    assert (rr["max_angular_speed"], rr["sphere_max_angular_speed"]) == (3.0, 2.0)
    r = teleoperate("O6", "y", duration=8.0, profile="fast", seed=seed)
    assert not r.summary["dropped"]
    ends = held_goals(r, 1)
    assert len(ends) >= 3, "the operator held no rotation about y"
    for goal, achieved, err in ends:
        assert abs(achieved - goal) < TOLERANCE, (goal, achieved, err)
    # The ball at the cubes' cap.
    text = MUJOCO_CONFIG.read_text()
    assert text.count("sphere_max_angular_speed = 2.0") == 1
    (tmp_path / "teleopd-mujoco.toml").write_text(text.replace("sphere_max_angular_speed = 2.0",
                                                               "sphere_max_angular_speed = 0.0"))
    monkeypatch.setattr(pipeline, "MUJOCO_CONFIG", tmp_path / "teleopd-mujoco.toml")
    r = pipeline.teleoperate("O6", "y", duration=8.0, profile="fast", seed=seed)
    assert r.summary["dropped"], "the ball kept up at 3 rad/s"


def test_deterministic_and_prediction_beats_holding():
    a = teleoperate("O4", "z", duration=2.0, predictor="attention-cnn", seed=5)
    b = teleoperate("O4", "z", duration=2.0, predictor="attention-cnn", seed=5)
    assert np.array_equal(a.achieved, b.achieved)
    hold = teleoperate("O4", "z", duration=2.0, predictor="hold", seed=5)
    assert a.summary["prediction_rms_rad"] < hold.summary["prediction_rms_rad"]


def test_the_intents_are_the_estimator_and_predictor_of_the_crates_over_the_same_operator():
    # The reference: the crates' own bindings composed here, one call each
    # (operator samples -> glove estimator with the shipped calibration and
    # the daemon's jitter filter (config/teleopd.toml's master.jitter_*) ->
    # the three-axis predictor asked `lookahead` ahead, every value taken the
    # filter's measured lag further along the prediction as the master does,
    # linear between samples), fed the glove stamps the daemon's master put
    # on its samples.
    seed, duration, lookahead = 4, 1.0, 4
    r = teleoperate("O4", "z", duration=duration, predictor="attention-cnn", link="ideal", lookahead=lookahead,
                    seed=seed)
    so = by_key("O4")
    size = so.size if so.shape == "cube" else 2 * so.size
    op = th.Operator(profile="steady", shape=so.shape, size=size, axis="z", duration=duration, rate=100.0,
                     seed=operator_seed(seed))
    master = tomllib.loads((th.REPO_ROOT / "config" / "teleopd.toml").read_text())["master"]
    assert master["jitter_cutoff_hz"] > 0
    est = th.IntentEstimator(contacts="glove", calibration=th.CALIBRATION,
                             jitter_cutoff_hz=master["jitter_cutoff_hz"], jitter_speed_gain=master["jitter_speed_gain"],
                             jitter_speed_cutoff_hz=master["jitter_speed_cutoff_hz"],
                             jitter_speed_floor_rise=master["jitter_speed_floor_rise"],
                             jitter_speed_floor_margin=master["jitter_speed_floor_margin"],
                             jitter_settle_s=master["jitter_settle_s"])
    pred = th.IntentPredictor.load(os.path.join(th.MODELS_DIR, "attention_cnn.safetensors"))
    horizon = min(pred.max_lookahead, 40)

    def along(theta, x):
        """The prediction x samples ahead (x >= 0), theta at 0; None where there is none."""
        k = math.floor(x)
        frac = x - k

        def at(j):
            if j == 0:
                return theta
            v = pred.predict(min(j, pred.max_lookahead))
            return None if v is None else np.asarray(v)

        a = at(k)
        if a is None or frac < 1e-9:
            return a
        b = at(k + 1)
        return None if b is None else a + (b - a) * frac

    theta, predicted, truth, lags = [], [], [], []
    for k, t in enumerate(r.t):
        sample = op.next_sample()
        assert sample is not None
        stamp = 1_000_000_000 + round(t * 1e9)  # the simulated clock starts at 1 s
        e = est.step(th.GloveSample(seq=k, stamp_ns=stamp, encoders=sample.encoders))
        th_k = np.asarray(e.theta)
        pred.push(stamp, th_k)
        shift = min(max(e.filter_lag_s * 100.0, 0.0), float(horizon - 1))
        now = along(th_k, shift)
        now = th_k if now is None else now
        p_k = along(th_k, lookahead + shift)
        theta.append(now)
        predicted.append(now if p_k is None else p_k)
        truth.append(th.mirror_rotation(np.asarray(sample.truth_rotation)))
        lags.append(e.filter_lag_s)
    assert len(r.t) == round(duration * 100)
    assert max(lags) > 0.002  # the filter ran and lagged
    np.testing.assert_allclose(r.truth, np.asarray(truth), rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.estimated, np.asarray(theta), rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.predicted, np.asarray(predicted), rtol=0, atol=1e-9)
    assert np.abs(r.estimated[:, 2]).max() > 0.02  # the operator moved


def test_the_summary_is_the_daemons_report_of_the_same_run():
    r = teleoperate("O4", "z", duration=1.0, predictor="hold", link="5g", seed=2)
    d, link = r.summary["daemon"], r.summary["link_stats"]
    # one intent per glove sample, all through the daemon's link
    assert d["intents_sent"] == link["sent"] == len(r.t) == 100
    assert 0 < d["slave_applied"] <= link["delivered"]
    assert 15.0 < d["link_delay_ms"][0] < 25.0
    assert abs(d["seconds"] - 1.0) < 1e-9
    # the daemon measured its round trip over the link and the slave's
    # goal error on MuJoCo's measured states
    assert d["round_trip_ms"][0] > 30.0
    assert np.isfinite(d["goal_error_rms_rad"])


def test_configuration_errors_name_the_layer_and_the_key():
    text = pipeline_config("cube", 0.05, "z", 1.0, "hold", "5g", 4, "steady", 0).replace(
        '[link]\n', '[link]\nlatency_ms = 3\n')
    with pytest.raises(th.StageError, match="telehand.sim.pipeline.*latency_ms"):
        th.Lockstep([(str(MUJOCO_CONFIG), MUJOCO_CONFIG.read_text()), ("telehand.sim.pipeline", text)])
    with pytest.raises(th.StageError, match="bad.toml"):
        th.Lockstep([("bad.toml", "[slave\n")])
    with pytest.raises(th.ArgumentError, match="predictor"):
        teleoperate("O4", "z", duration=0.1, predictor="oracle")


def test_the_operators_motion_reaches_the_daemon_and_a_bad_one_names_the_layer():
    layer = pipeline_config("cube", 0.05, "z", 1.0, "hold", "5g", 4, "steady", 0, motion="via-points")
    base = (str(MUJOCO_CONFIG), MUJOCO_CONFIG.read_text())
    assert th.daemon_config([base, ("telehand.sim.pipeline", layer)])["master"]["motion"] == "via-points"
    assert th.daemon_config([base])["master"]["motion"] == "move-and-wait"
    bad = layer.replace('"via-points"', '"waves"')
    with pytest.raises(th.StageError, match="telehand.sim.pipeline.*master.motion.*waves"):
        th.daemon_config([base, ("telehand.sim.pipeline", bad)])


def test_a_personalised_operator_reaches_the_daemon_and_a_bad_seed_names_the_layer():
    # `profile="fast#77"`: the fast profile varied by seed 77, as `teleopd eval --operators` takes it.
    layer = pipeline_config("cube", 0.05, "z", 1.0, "hold", "5g", 4, "fast#77", 0)
    base = (str(MUJOCO_CONFIG), MUJOCO_CONFIG.read_text())
    assert th.daemon_config([base, ("telehand.sim.pipeline", layer)])["master"]["operator"] == "fast#77"
    bad = layer.replace('"fast#77"', '"fast#seven"')
    with pytest.raises(th.StageError, match="telehand.sim.pipeline.*master.operator.*seed"):
        th.daemon_config([base, ("telehand.sim.pipeline", bad)])


def test_the_operator_summary_tells_runs_without_a_hold_and_the_estimates_misses():
    from telehand.sim.fidelity import summarise

    def run(dropped=False, holds=3, reached=3, estimate_missed=0, lag_ms=5.0, rms=0.05):
        return {"dropped": dropped, "holds": holds, "holds_reached": reached, "holds_estimate_missed": estimate_missed,
                "lag_ms": lag_ms, "robot_lag_ms": lag_ms + (90.0 if dropped else 0.0), "rms_share": rms, "gain": 1.0}

    rows = [
        run(),  # full, within 15 ms and 10 %
        run(lag_ms=20.0),  # full, late
        run(holds=0, reached=0),  # nothing to reach: not full, no hold
        run(reached=2, estimate_missed=1),  # missed one the estimate missed too
        run(reached=2),  # missed one the estimate reached
        run(dropped=True, reached=1, estimate_missed=1),  # a drop counts as a drop only
    ]
    m = summarise(rows)
    assert (m["runs"], m["full"], m["lag_ok"], m["dropped"]) == (6, 2, 1, 1)
    assert (m["no_hold"], m["estimate_missed"]) == (1, 1)
    assert m["robot_lag_max"] == 20.0  # the dropped run's does not count
