"""telehand from Python: the Rust crates at full speed with numpy arrays.

The compiled module ``telehand._telehand`` (pyo3) holds everything; this
package re-exports it and adds the two-way :class:`Link` and the MuJoCo
simulation (:mod:`telehand.sim`, needs ``pip install mujoco``).

>>> import telehand as th
>>> model = th.Model.from_urdf(th.ALLEGRO_URDF)
>>> data = th.Data(model)
>>> th.frames_forward_kinematics(model, data, model.neutral())
>>> data.frame_placement(model.frame_id("index_tip")).shape
(4, 4)

Errors: every exception is a :class:`TelehandError`; argument errors are
:class:`ShapeError` / :class:`ArgumentError` (also ``ValueError``) and
:class:`DTypeError` (also ``TypeError``).
"""

from __future__ import annotations

from pathlib import Path

from ._telehand import (
    GLOVE_ENCODERS,
    HAND_JOINTS,
    ArgumentError,
    Channel,
    ControllerError,
    Data,
    DTypeError,
    Estimate,
    GloveError,
    GloveSample,
    Grasp,
    HandController,
    HandPlant,
    IntentError,
    IntentEstimator,
    IntentPredictor,
    LinkError,
    Lockstep,
    Model,
    ModelError,
    ObjectModel,
    Operator,
    Predictor,
    PredictorError,
    SampleRejected,
    ShapeError,
    StageError,
    TelehandError,
    __version__,
    compute_generalized_gravity,
    crba,
    daemon_config,
    encoder_names,
    exp3,
    export_dataset,
    forward_dynamics,
    frame_jacobian,
    frame_placements_batch,
    frames_forward_kinematics,
    log3,
    message_sizes,
    message_type_names,
    message_layouts,
    mirror_rotation,
    nonlinear_effects,
    operator_profiles,
    rnea,
    service_names,
)

#: The repository root when running from a checkout (urdf/, models/ live there).
REPO_ROOT = Path(__file__).resolve().parents[2]
#: The Allegro hand's URDF of the checkout.
ALLEGRO_URDF = str(REPO_ROOT / "urdf" / "allegro_hand_right.urdf")
#: The Dexmo glove's URDF of the checkout.
GLOVE_URDF = str(REPO_ROOT / "urdf" / "dexmo_glove_left.urdf")
#: The trained predictors of the checkout.
MODELS_DIR = str(REPO_ROOT / "models")
#: The synthetic operator's calibration, as the daemon's default uses it.
CALIBRATION = str(REPO_ROOT / "calibration" / "synthetic-steady.toml")


class Link:
    """A two-way emulated link: ``forward`` (master to slave) and
    ``backward`` (slave to master) channels of the same profile on
    independent random streams of one seed, as the daemon's link stage."""

    def __init__(self, profile: str = "5g", seed: int = 0) -> None:
        self.forward = Channel(profile, seed, 0)
        self.backward = Channel(profile, seed, 1)

    def __repr__(self) -> str:
        return f"Link({self.forward.profile_name!r})"


__all__ = [
    "ALLEGRO_URDF",
    "GLOVE_ENCODERS",
    "GLOVE_URDF",
    "HAND_JOINTS",
    "MODELS_DIR",
    "CALIBRATION",
    "REPO_ROOT",
    "ArgumentError",
    "Channel",
    "ControllerError",
    "DTypeError",
    "Data",
    "Estimate",
    "GloveError",
    "GloveSample",
    "Grasp",
    "HandController",
    "HandPlant",
    "IntentError",
    "IntentEstimator",
    "IntentPredictor",
    "Link",
    "LinkError",
    "Lockstep",
    "Model",
    "ModelError",
    "ObjectModel",
    "Operator",
    "Predictor",
    "PredictorError",
    "SampleRejected",
    "ShapeError",
    "StageError",
    "TelehandError",
    "__version__",
    "compute_generalized_gravity",
    "crba",
    "daemon_config",
    "encoder_names",
    "exp3",
    "export_dataset",
    "forward_dynamics",
    "frame_jacobian",
    "frame_placements_batch",
    "frames_forward_kinematics",
    "log3",
    "message_sizes",
    "message_type_names",
    "message_layouts",
    "mirror_rotation",
    "nonlinear_effects",
    "operator_profiles",
    "rnea",
    "service_names",
]
