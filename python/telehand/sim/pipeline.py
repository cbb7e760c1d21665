"""The whole teleoperation loop in one call, on MuJoCo:

synthetic operator (glove encoders) -> intent estimator (Algorithm 2) ->
predictor (per axis, lookahead m) -> emulated link (e.g. 5g) -> the Rust
controller -> the simulated Allegro hand holding one of the paper's objects.

Everything runs on one simulated clock, so a call is deterministic for a
seed. The goal the robot receives is the *estimated* (and predicted) intent,
as in the daemon; the trace keeps the operator's true rotation beside it.

>>> from telehand.sim.pipeline import teleoperate
>>> r = teleoperate("O4", "z", duration=2.0)      # doctest: +SKIP
>>> r.summary["tracking_rms_rad"]                 # doctest: +SKIP
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

import telehand as th

from .evaluate import INSET, SIM_CONTROLLER, SOLREF, grasp_spec
from .loop import Simulation
from .objects import by_key

#: The lookahead the predictor is asked for when none is given: the 5g
#: one-way delay (20 ms) plus the controller's response lag (~20 ms), at
#: 100 Hz, as the daemon's automatic choice arrives at. (The robot's goal
#: comes from the whole predicted trajectory, as in the daemon; this one
#: sample is only what the trace calls `predicted`.)
DEFAULT_LOOKAHEAD = 4

#: The daemon's controller with the MuJoCo plant (config/teleopd-mujoco.toml):
#: resolved rate at 100 Hz with the goal's rate fed forward, eta 4 and at
#: most 1 rad/s (MuJoCo's soft contacts shake loose at the Rust plant's
#: eta 8), on the simulation's gains.
PIPELINE_CONTROLLER = {
    **SIM_CONTROLLER,
    "resolved_rate": {"rate_hz": 100.0, "feed_forward": True, "eta": 4.0, "max_angular_speed": 1.0},
}

#: The robot's response lag the slave adds to each intent's own delay when it
#: picks the sample of the predicted trajectory (the daemon's first guess,
#: master.response_lag_ms; the daemon then measures it online).
RESPONSE_LAG_S = 0.02

#: Samples of the predicted trajectory an intent carries (msgs::INTENT_HORIZON).
HORIZON = 40


def goal_from(theta, omega, horizon, age_s: float, period_s: float = 0.01):
    """The slave's goal from one intent (`SlaveStage::goal_from`): the sample
    of the predicted trajectory `age_s` + the response lag ahead of the
    intent's glove sample, linearly interpolated, and the trajectory's rate
    there; past its end, the end at rest. Without a trajectory, the estimate
    and its rate."""
    if horizon is None or len(horizon) == 0:
        return np.asarray(theta), np.asarray(omega)
    k = (age_s + RESPONSE_LAG_S) / period_s
    pts = np.vstack([theta, horizon])
    if k >= len(horizon):
        return pts[-1], np.zeros(3)
    i = int(np.floor(k))
    s = k - i
    return pts[i] + (pts[i + 1] - pts[i]) * s, (pts[i + 1] - pts[i]) / period_s


@dataclass
class PipelineResult:
    """Per 10 ms glove period: time, the operator's true rotation (mirrored
    into the hand frame), the estimated intent θ, the predicted θ sent, the
    goal the robot applied (after the link), and the object's rotation."""

    t: np.ndarray
    truth: np.ndarray
    estimated: np.ndarray
    predicted: np.ndarray
    applied: np.ndarray
    achieved: np.ndarray
    summary: dict = field(default_factory=dict)


def _predictor(kind: str) -> th.IntentPredictor:
    """The daemon's predictor of the three axes (a model: one pass for θx, θy, θz)."""
    if kind == "attention-cnn":
        return th.IntentPredictor.load(os.path.join(th.MODELS_DIR, "attention_cnn.safetensors"))
    if kind == "lstm":
        return th.IntentPredictor.load(os.path.join(th.MODELS_DIR, "lstm.safetensors"))
    if kind == "constant-velocity":
        return th.IntentPredictor.constant_velocity(6, HORIZON)
    if kind == "hold":
        return th.IntentPredictor.hold(HORIZON)
    raise th.ArgumentError(f"unknown predictor {kind!r} (attention-cnn, lstm, constant-velocity, hold)")


def teleoperate(
    obj: str = "O4",
    axis: str = "z",
    duration: float = 4.0,
    predictor: str = "attention-cnn",
    link: str = "5g",
    lookahead: int = DEFAULT_LOOKAHEAD,
    profile: str = "steady",
    seed: int = 0,
) -> PipelineResult:
    """Runs `duration` s of teleoperation of object `obj` (O1-O12) about
    `axis` over the `link` profile with `predictor`; returns the trace and a
    summary (tracking error of the object against the estimated intent at
    the same instant, with and without the robot's lag; drops)."""
    so = by_key(obj)
    size = so.size if so.shape == "cube" else 2 * so.size
    operator = th.Operator(profile=profile, shape=so.shape, size=size, axis=axis, duration=duration, rate=100.0, seed=seed)
    # The daemon's estimator: the operator's grasp as the glove measures it,
    # with the synthetic operator's shipped calibration.
    estimator = th.IntentEstimator(contacts="glove", calibration=th.CALIBRATION)
    pred = _predictor(predictor)
    channel = th.Channel(link, seed, 1)
    sim = Simulation(so, PIPELINE_CONTROLLER, inset=INSET, solref=SOLREF, grasp_spec=grasp_spec(so))

    glove_ns, tick_ns = 10_000_000, round(sim.control_dt * 1e9)
    rows: dict[str, list] = {k: [] for k in ("t", "truth", "estimated", "predicted", "applied", "achieved")}
    applied = np.zeros(3)
    newest = -1
    latest = None
    now = 0
    next_glove = 0
    end = round(duration * 1e9)
    seq = 0
    while now < end:
        if now >= next_glove:
            next_glove += glove_ns
            sample = operator.next_sample()
            if sample is None:
                break
            est = estimator.step(th.GloveSample(seq=sample.seq, stamp_ns=now, encoders=sample.encoders))
            theta = np.asarray(est.theta)
            predicted = theta.copy()
            pred.push(now, theta)
            v = pred.predict(min(lookahead, pred.max_lookahead)) if lookahead > 0 else None
            if v is not None:
                predicted = v
            horizon = None
            if predictor != "hold":
                rows_h = []
                for m in range(1, min(HORIZON, pred.max_lookahead) + 1):
                    vals = pred.predict(m)
                    if vals is None:
                        break
                    rows_h.append(vals)
                horizon = np.asarray(rows_h, dtype=np.float64).reshape(-1, 3)
            channel.push((seq, now, theta, np.asarray(est.omega), horizon), now)
            seq += 1
            rows["t"].append(now * 1e-9)
            rows["truth"].append(th.mirror_rotation(np.asarray(sample.truth_rotation)))
            rows["estimated"].append(theta)
            rows["predicted"].append(predicted)
            rows["applied"].append(applied.copy())
            rows["achieved"].append(sim.object_rotation())
        for (s, stamp, theta_i, omega_i, horizon_i), *_ in channel.pop_ready(now):
            if s > newest:  # never apply an older intent than the newest applied
                newest = s
                latest = (stamp, theta_i, omega_i, horizon_i)
                goal, _ = goal_from(theta_i, omega_i, horizon_i, (now - stamp) * 1e-9)
                sim.set_goal(goal)
        if latest is not None:
            stamp, theta_i, omega_i, horizon_i = latest
            goal, rate = goal_from(theta_i, omega_i, horizon_i, (now - stamp) * 1e-9)
            applied = goal
            sim.controller.track(sim.goal_pose(goal), rate)
        sim.tick()
        now += tick_ns

    a = {k: np.asarray(v) for k, v in rows.items()}
    r = PipelineResult(a["t"], a["truth"], a["estimated"], a["predicted"], a["applied"], a["achieved"])
    err = np.linalg.norm(r.achieved - r.estimated, axis=1)
    r.summary = {
        "object": obj,
        "axis": axis,
        "predictor": predictor,
        "link": link,
        "lookahead": lookahead,
        "tracking_rms_rad": float(np.sqrt(np.mean(err**2))),
        "prediction_rms_rad": float(
            np.sqrt(np.mean(np.sum((r.predicted[:-lookahead or None] - r.estimated[lookahead:]) ** 2, axis=1))))
        if lookahead > 0
        else 0.0,
        "dropped": sim.dropped_at is not None,
        "link_stats": channel.stats(),
    }
    return r
