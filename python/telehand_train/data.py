"""Loading the glove dataset and cutting it into windows.

The dataset is the safetensors file of ``crates/glove/DATASET.md``
(``cargo run -p telehand-glove --release --example export_dataset -- --out F``):
per split ``S`` in train/val/test, ``S/theta_est`` (n, T, 3) float32 - θ per
axis as the intent estimator produces it (what the daemon feeds the
predictor) - beside ``S/theta_true`` (ground truth) and ``S/axis`` (n,) the
axis each sequence rotates about. Splits are by operator *and* object, so the
test split holds operators and objects never seen in training.

:func:`standin_sequences` is a **test-only stand-in** (smooth move-and-wait
profiles with tremor and noise) used by the Python tests and for smoke runs
when no glove dataset is at hand. It is not the glove crate's operator model
and no shipped model or reported number is trained or measured on it.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

SPLITS = ("train", "val", "test")


@dataclass
class Split:
    """One split: θ series (n, T, 3) float64 and the rotation axis of each."""

    theta: np.ndarray
    axis: np.ndarray
    truth: np.ndarray | None = None


def file_hash(path: str | Path) -> str:
    """sha256 of a file (the "training data hash" in model metadata)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return "sha256:" + h.hexdigest()


def load_glove_dataset(path: str | Path, signal: str = "theta_est") -> dict[str, Split]:
    """The three splits of a glove dataset file."""
    from safetensors.numpy import load_file

    t = load_file(str(path))
    out = {}
    for s in SPLITS:
        key = f"{s}/{signal}"
        if key not in t:
            raise KeyError(f"{path}: no tensor {key!r} (have {sorted(t)[:8]}...)")
        truth = t.get(f"{s}/theta_true")
        out[s] = Split(
            theta=t[key].astype(np.float64),
            axis=t[f"{s}/axis"].astype(np.int64),
            truth=None if truth is None else truth.astype(np.float64),
        )
    return out


def series(split: Split, axes: str = "all") -> list[np.ndarray]:
    """Series from a split: ``"all"`` three axes of every sequence (1-D each),
    ``"motion"`` only the rotation axis (1-D), ``"channels"`` the (T, 3) θ of each sequence."""
    out = []
    for k in range(split.theta.shape[0]):
        if axes == "channels":
            out.append(split.theta[k])
        elif axes == "motion":
            out.append(split.theta[k, :, split.axis[k]])
        else:
            out.extend(split.theta[k, :, a] for a in range(split.theta.shape[2]))
    return out


def windows(seqs: list[np.ndarray], r: int, m: int, stride: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Sliding windows: inputs (N, r, C) and futures (N, m, C), float64.

    Each series is (T,) (one axis, C = 1) or (T, C) (axes as channels). A
    window ends at every t = r-1, r-1+stride, ... with t + m <= T-1: input
    s[t-r+1..=t], future s[t+1..=t+m].
    """
    xs, ys = [], []
    c = 1
    for s in seqs:
        s = np.asarray(s, dtype=np.float64)
        if s.ndim == 1:
            s = s[:, None]
        c = s.shape[1]
        n = len(s) - r - m + 1
        if n <= 0:
            continue
        idx = np.arange(0, n, stride)
        full = np.lib.stride_tricks.sliding_window_view(s, r + m, axis=0)[idx]  # (n, C, r+m)
        full = full.transpose(0, 2, 1)
        xs.append(full[:, :r])
        ys.append(full[:, r:])
    if not xs:
        return np.zeros((0, r, c)), np.zeros((0, m, c))
    return np.concatenate(xs), np.concatenate(ys)


def standin_sequences(n: int, length: int = 400, seed: int = 0) -> list[np.ndarray]:
    """TEST-ONLY stand-in series (rad, 100 Hz): move-and-wait sigmoid moves, tremor, noise."""
    rng = np.random.default_rng(seed)
    out = []
    t = np.arange(length) / 100.0
    for _ in range(n):
        theta = np.zeros(length)
        start = rng.uniform(-1, 1)
        pos, time = start, 0.0
        while time < t[-1]:
            dur = rng.uniform(0.4, 1.2)
            amp = rng.uniform(-0.8, 0.8)
            u = np.clip((t - time) / dur, 0, 1)
            theta += amp * (10 * u**3 - 15 * u**4 + 6 * u**5)
            pos += amp
            time += dur + rng.uniform(0.2, 0.8)
        theta += start
        theta += 0.004 * np.sin(2 * np.pi * rng.uniform(8, 12) * t + rng.uniform(0, 6.3))
        theta += rng.normal(0, 0.001, length)
        out.append(theta)
    return out
