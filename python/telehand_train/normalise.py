"""Input normalisation, identical in Python and Rust (``crates/predictor``).

A window ``x = [θ(t-r+1), ..., θ(t)]`` becomes ``(x - θ(t)) / scale``: the
window relative to its last sample, divided by a fixed ``scale`` (rad) that
is stored in the model's metadata. The network outputs
``y ∈ R^m``, normalised the same way, and the prediction is
``θ̂(t+k) = θ(t) + scale * y[k-1]``. The model is therefore indifferent to
where an angle starts: adding a constant to the window adds the same
constant to every prediction (exactly, up to float rounding).

The subtraction is done in float64 and the difference cast to float32 for
the network; the network's float32 output is scaled and added back in
float64. Rust does the same.
"""

from __future__ import annotations

import numpy as np

NAME = "relative_last"


def normalise(windows: np.ndarray, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """(..., r, C) float64 windows -> (float32 normalised windows, float64 last samples (..., C))."""
    w = np.asarray(windows, dtype=np.float64)
    last = w[..., -1:, :]
    return ((w - last) / scale).astype(np.float32), last[..., 0, :]


def normalise_target(future: np.ndarray, last: np.ndarray, scale: float) -> np.ndarray:
    """(..., m, C) float64 future values -> float32 normalised targets."""
    return ((np.asarray(future, dtype=np.float64) - last[..., None, :]) / scale).astype(np.float32)


def denormalise(y: np.ndarray, last: np.ndarray, scale: float) -> np.ndarray:
    """(..., m, C) network output -> (..., m, C) float64 predictions θ̂(t+1..t+m)."""
    return last[..., None, :] + scale * np.asarray(y, dtype=np.float64)
