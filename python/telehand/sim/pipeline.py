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

from .evaluate import INSET, SIM_CONTROLLER, SOLREF
from .loop import Simulation
from .objects import by_key

#: The lookahead the predictor is asked for when none is given: the 5g
#: one-way delay (20 ms) plus the controller's response lag (~50 ms), at
#: 100 Hz, as the daemon's automatic choice arrives at.
DEFAULT_LOOKAHEAD = 8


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


def _predictor(kind: str) -> th.Predictor:
    if kind == "attention-cnn":
        return th.Predictor.load(os.path.join(th.MODELS_DIR, "attention_cnn.safetensors"))
    if kind == "lstm":
        return th.Predictor.load(os.path.join(th.MODELS_DIR, "lstm.safetensors"))
    if kind == "constant-velocity":
        return th.Predictor.constant_velocity(6, 20)
    if kind == "hold":
        return th.Predictor.hold(20)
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
    estimator = th.IntentEstimator()
    preds = [_predictor(predictor) for _ in range(3)]
    channel = th.Channel(link, seed, 1)
    sim = Simulation(so, SIM_CONTROLLER, inset=INSET, solref=SOLREF)

    glove_ns, tick_ns = 10_000_000, round(sim.control_dt * 1e9)
    rows: dict[str, list] = {k: [] for k in ("t", "truth", "estimated", "predicted", "applied", "achieved")}
    applied = np.zeros(3)
    newest = -1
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
            for k, p in enumerate(preds):
                p.push(now, float(theta[k]))
                v = p.predict(min(lookahead, p.max_lookahead)) if lookahead > 0 else None
                if v is not None:
                    predicted[k] = v
            channel.push((seq, predicted), now)
            seq += 1
            rows["t"].append(now * 1e-9)
            rows["truth"].append(th.mirror_rotation(np.asarray(sample.truth_rotation)))
            rows["estimated"].append(theta)
            rows["predicted"].append(predicted)
            rows["applied"].append(applied.copy())
            rows["achieved"].append(sim.object_rotation())
        for (s, goal), *_ in channel.pop_ready(now):
            if s > newest:  # never apply an older intent than the newest applied
                newest = s
                applied = goal
                sim.set_goal(goal)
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
