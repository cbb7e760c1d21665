"""The whole teleoperation loop in one call, on MuJoCo, through the
daemon's own stages:

synthetic operator (glove encoders) -> teleopd's master (intent estimator,
predictor per axis, lookahead m) -> teleopd's link (e.g. 5g) -> teleopd's
slave (the Rust controller) -> the simulated Allegro hand holding one of
the paper's objects.

The master, link and slave are teleopd's (``telehand.Lockstep``: the loop
of ``teleopd sim``, the stages the processes of ``teleopd run`` run), built
from the daemon's MuJoCo configuration (``config/teleopd-mujoco.toml``)
with the call's operator, object, predictor, link, lookahead and seed on
top; MuJoCo is the slave's external plant, as ``python -m
telehand.sim.plant`` is for the daemon (the same ``TorqueHand``, holding
the slave's object: the paper object's shape and size, 50 g of plastic), here
stepped in the same thread: the slave's commands in (zero-order hold), the
measured hand and object state out, once per plant period. Nothing of the
master, the link or the slave is re-implemented here, so the figures are
the daemon's on MuJoCo; ``summary["daemon"]`` holds the daemon's own
report of the run.

Everything runs on one simulated clock, so a call is deterministic for a
seed. The goal the robot receives is the *estimated* (and predicted)
intent; the trace keeps the operator's true rotation beside it.

>>> from telehand.sim.pipeline import teleoperate
>>> r = teleoperate("O4", "z", duration=2.0)      # doctest: +SKIP
>>> r.summary["tracking_rms_rad"]                 # doctest: +SKIP
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field

import numpy as np

import telehand as th

from .hand import TorqueHand
from .objects import by_key

#: The lookahead the predictor is asked for when none is given: the 5g
#: one-way delay (20 ms) plus the controller's response lag (~20 ms), at
#: 100 Hz, as the daemon's automatic choice arrives at. (The robot's goal
#: comes from the whole predicted trajectory; this one sample is only what
#: the trace calls `predicted`.)
DEFAULT_LOOKAHEAD = 4

#: The daemon's configuration with the MuJoCo plant: its controller gains
#: and limits and the grasp inset are the pipeline's.
MUJOCO_CONFIG = th.REPO_ROOT / "config" / "teleopd-mujoco.toml"

#: The predictors teleopd knows (`master.predictor`) and their weights.
PREDICTORS = {
    "attention-cnn": "attention_cnn.safetensors",
    "lstm": "lstm.safetensors",
    "constant-velocity": None,
    "kalman": None,
    "hold": None,
}

def operator_seed(seed: int) -> int:
    """The synthetic operator's seed of teleopd's first task for `run.seed`
    (its master: seed × 1 000 003 + task index, wrapping at 64 bits)."""
    return (seed * 1_000_003) % (1 << 64)


def _toml(v: object) -> str:
    """A TOML value: strings and numbers (JSON's forms are TOML's), arrays, inline tables."""
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml(x)}" for k, x in v.items()) + " }"
    if isinstance(v, list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    if isinstance(v, float):
        return repr(v)
    return json.dumps(v)


def pipeline_config(
    shape: str, size: float, axis: str, duration: float, predictor: str, link: str, lookahead: int, profile: str,
    seed: int, motion: str = "move-and-wait",
) -> str:
    """The call's layer over ``config/teleopd-mujoco.toml`` (TOML): one task
    of the synthetic operator (its profile and `master.motion`), the object,
    the predictor and its weights, a fixed lookahead, the link profile both
    ways, the seed; paths absolute (the bindings may run anywhere)."""
    if predictor not in PREDICTORS:
        raise th.ArgumentError(f"unknown predictor {predictor!r} ({', '.join(PREDICTORS)})")
    if lookahead < 0:
        raise th.ArgumentError(f"lookahead {lookahead}: a number of samples >= 0")
    sections: dict[str, dict[str, object]] = {
        "run": {"seed": seed, "duration_s": float(duration)},
        "master": {
            "operator": profile,
            "motion": motion,
            "tasks": [{"axis": axis, "shape": shape, "size_m": float(size), "duration_s": float(duration)}],
            "predictor": predictor,
            "calibration": th.CALIBRATION,
            "lookahead": lookahead,
        },
        "link": {"to_robot": link, "to_operator": link},
        "slave": {"shape": shape, "size_m": float(size), "urdf": th.ALLEGRO_URDF},
    }
    weights = PREDICTORS[predictor]
    if weights is not None:
        sections["master"]["model"] = os.path.join(th.MODELS_DIR, weights)
    return "\n".join(f"[{name}]\n" + "".join(f"{k} = {_toml(v)}\n" for k, v in keys.items())
                     for name, keys in sections.items())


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


def teleoperate(
    obj: str = "O4",
    axis: str = "z",
    duration: float = 4.0,
    predictor: str = "attention-cnn",
    link: str = "5g",
    lookahead: int = DEFAULT_LOOKAHEAD,
    profile: str = "steady",
    seed: int = 0,
    motion: str = "move-and-wait",
) -> PipelineResult:
    """Runs `duration` s of teleoperation of an object of the shape and
    size of `obj` (O1-O12; the slave's and the daemon's MuJoCo plant's
    object is 50 g of plastic whatever the paper's material) about `axis` over the `link` profile with `predictor` (teleopd's:
    attention-cnn, lstm, constant-velocity, kalman, hold) asked `lookahead`
    samples ahead, the operator moving as `motion` says (`master.motion`:
    move-and-wait, sines, via-points); returns the trace and a summary (tracking error of the
    object against the estimated intent at the same instant; prediction
    error; drops; the link's counters; the daemon's own report)."""
    so = by_key(obj)
    size = so.size if so.shape == "cube" else 2 * so.size  # the slave's size_m: side or diameter
    layers = [
        (str(MUJOCO_CONFIG), MUJOCO_CONFIG.read_text()),
        ("telehand.sim.pipeline", pipeline_config(so.shape, size, axis, duration, predictor, link, lookahead, profile,
                                                  seed, motion)),
    ]
    run = th.Lockstep(layers)
    if not run.external_plant:
        raise th.ArgumentError(f"{MUJOCO_CONFIG}: slave.plant must be \"external\" (MuJoCo is the plant)")
    # The daemon's MuJoCo plant: the slave's object (the paper object's
    # shape and size; 50 g, plastic) in the grasp the slave plans on it.
    inset, grasp = _slave_grasp()
    hand = TorqueHand(so.shape, size, inset, grasp=grasp)
    dt = run.period_ns * 1e-9
    names = th.service_names()
    glove_svc, intent_svc, command_svc = names["GLOVE"], names["INTENT_TX"], names["HAND_COMMAND"]

    rows: dict[str, list] = {k: [] for k in ("t", "truth", "estimated", "predicted", "applied", "achieved")}
    t0 = run.now_ns
    end = t0 + round(duration * 1e9)
    intent_seq = 0
    _measured(run, hand, 0)  # the hand as it starts, for the slave's first tick
    while run.now_ns < end:
        sent = run.step()
        if sent is None:
            break
        gloves = {m["seq"]: m for svc, m in sent if svc == glove_svc}
        for svc, m in sent:
            if svc == intent_svc:
                g = gloves[m["glove_seq"]]
                rows["t"].append((g["stamp_ns"] - t0) * 1e-9)
                rows["truth"].append(th.mirror_rotation(g["truth_rotation"]))
                rows["estimated"].append(m["theta"])
                rows["predicted"].append(m["theta_predicted"])
                rows["applied"].append(run.goal())
                rows["achieved"].append(hand.sim.object_rotation())
            elif svc == command_svc and hand.apply(m["tau"]):
                intent_seq = m["intent_seq"]
        hand.step(dt)
        _measured(run, hand, intent_seq)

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
        "dropped": hand.sim.dropped_at is not None,
        "link_stats": run.link_stats(),
        "daemon": run.summary(),
    }
    return r


def _measured(run: th.Lockstep, hand: TorqueHand, intent_seq: int) -> None:
    """MuJoCo's state now, to the slave (its `PLANT_STATE`)."""
    m = hand.measurement()
    run.measured(m["q"], m["qd"], m["tau"], m["position"], m["orientation"], m["object_rotation"],
                 m["contact_normal_n"], intent_seq)


def _slave_grasp() -> tuple[float, str]:
    """`slave.grasp_inset_m` and `slave.grasp` of the MuJoCo configuration
    (the grasp the slave plans, this far inside the object)."""
    import tomllib

    with open(MUJOCO_CONFIG, "rb") as f:
        slave = tomllib.load(f).get("slave", {})
    return float(slave.get("grasp_inset_m", 0.0)), str(slave.get("grasp", "tripod"))
