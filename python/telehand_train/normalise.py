"""Input normalisation, identical in Python and Rust (``crates/predictor``).

A window ``x = [θ(t-r+1), ..., θ(t)]`` becomes ``(x - θ(t)) / scale``: the
window relative to its last sample, divided by a fixed ``scale`` (rad) that
is stored in the model's metadata. The network outputs ``y ∈ R^m``, a
residual over a simple prediction ``b(t+k)``::

    θ̂(t+k) = b(t+k) + scale * y[k-1]
    b(t+k) = θ(t)                                   "relative_last" (hold)
    b(t+k) = θ(t) + k * (θ(t) - θ(t-K)) / K         "relative_last_cv", K = cv_window

so a network whose output is zero *is* hold or constant velocity over the
last K samples, and training learns only what those miss. Either way the
model is indifferent to where an angle starts: adding a constant to the
window adds the same constant to every prediction (exactly, up to float
rounding).

The subtraction is done in float64 and the difference cast to float32 for
the network; the network's float32 output is scaled and added back in
float64. Rust does the same.
"""

from __future__ import annotations

import numpy as np

NAME = "relative_last"
NAME_CV = "relative_last_cv"


def name(cv_window: int) -> str:
    """The metadata ``normalisation`` for a residual over hold (0) or constant velocity over K samples."""
    return NAME_CV if cv_window else NAME


def normalise(windows: np.ndarray, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """(..., r, C) float64 windows -> (float32 normalised windows, float64 last samples (..., C))."""
    w = np.asarray(windows, dtype=np.float64)
    last = w[..., -1:, :]
    return ((w - last) / scale).astype(np.float32), last[..., 0, :]


def baseline(windows: np.ndarray, m: int, cv_window: int = 0) -> np.ndarray:
    """(..., r, C) float64 windows -> (..., m, C) float64 simple predictions b(t+1..t+m)."""
    w = np.asarray(windows, dtype=np.float64)
    last = w[..., -1, :]
    k = np.arange(1, m + 1, dtype=np.float64)[:, None]
    if not cv_window:
        return np.broadcast_to(last[..., None, :], last.shape[:-1] + (m, last.shape[-1])).copy()
    if cv_window >= w.shape[-2]:
        raise ValueError(f"cv_window {cv_window} needs a window longer than {w.shape[-2]}")
    v = (last - w[..., -1 - cv_window, :]) / cv_window
    return last[..., None, :] + k * v[..., None, :]


def _expand(base: np.ndarray, like: np.ndarray) -> np.ndarray:
    base = np.asarray(base, dtype=np.float64)
    return base[..., None, :] if base.ndim == like.ndim - 1 else base


def normalise_target(future: np.ndarray, base: np.ndarray, scale: float) -> np.ndarray:
    """(..., m, C) float64 future values -> float32 normalised targets; ``base`` is
    :func:`baseline` (..., m, C) or the last samples (..., C) (hold)."""
    f = np.asarray(future, dtype=np.float64)
    return ((f - _expand(base, f)) / scale).astype(np.float32)


def denormalise(y: np.ndarray, base: np.ndarray, scale: float) -> np.ndarray:
    """(..., m, C) network output -> (..., m, C) float64 predictions θ̂(t+1..t+m)."""
    y = np.asarray(y, dtype=np.float64)
    return _expand(base, y) + scale * y
