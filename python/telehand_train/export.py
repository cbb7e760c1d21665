"""Export of trained models to safetensors (with metadata) and golden vectors.

Metadata (the safetensors ``__metadata__``, all strings) - read and checked by
``crates/predictor`` (``ModelMeta``):

=================  ==========================================================
``format``         ``"telehand-predictor"``
``version``        ``"1"`` (format version; Rust refuses others)
``architecture``   ``"attention_cnn"`` or ``"lstm"``
``config``         JSON of the hyper-parameters (r, m, channels, ...)
``r``, ``m``       window length and output length (also in ``config``)
``channels``       1 (per axis) or 3
``normalisation``  ``"relative_last"`` (a residual over hold) or
                   ``"relative_last_cv"`` (a residual over constant velocity,
                   see :mod:`telehand_train.normalise`)
``cv_window``      K of the constant-velocity base (``"0"`` for hold)
``scale``          the fixed scale (rad), decimal
``data_hash``      sha256 of the training dataset file
``data``           JSON: dataset file name, signal, axes, stride
``training``       JSON: optimiser, lr, batch, epochs run, best epoch, losses
``created_by``     ``"telehand_train <version>"``
``checksum``       ``"sha256:<hex>"`` of the other entries, the tensor table and
                   the tensor data (:mod:`telehand_train.checksum`); Rust
                   refuses a file whose content does not match
=================  ==========================================================

Tensors are the ``state_dict`` entries, float32, names as PyTorch gives them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch

from . import FORMAT, FORMAT_VERSION
from . import checksum
from .models import build
from .normalise import baseline, denormalise, normalise
from .normalise import name as norm_name


def save_model(model: torch.nn.Module, path: str | Path, scale: float, data: dict, training: dict, data_hash: str,
               cv_window: int = 0) -> dict:
    """Writes ``model`` to ``path`` with the metadata above; returns the metadata."""
    from safetensors.torch import save_file

    cfg = model.cfg.to_dict()
    meta = {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        "architecture": model.architecture,
        "config": json.dumps(cfg, sort_keys=True),
        "r": str(cfg["r"]),
        "m": str(cfg["m"]),
        "channels": str(cfg["channels"]),
        "normalisation": norm_name(cv_window),
        "cv_window": str(int(cv_window)),
        "scale": repr(float(scale)),
        "data_hash": data_hash,
        "data": json.dumps(data, sort_keys=True),
        "training": json.dumps(training, sort_keys=True),
        "created_by": f"telehand_train {FORMAT_VERSION}",
    }
    tensors = {k: v.detach().to(torch.float32).contiguous().clone() for k, v in model.state_dict().items()}
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    save_file(tensors, str(path), metadata=meta)
    meta[checksum.KEY] = checksum.stamp(path)
    return meta


def load_model(path: str | Path) -> tuple[torch.nn.Module, dict]:
    """A model and its metadata from a safetensors file written by :func:`save_model`."""
    from safetensors import safe_open
    from safetensors.torch import load_file

    checksum.verify(path)
    with safe_open(str(path), framework="pt") as f:
        meta = f.metadata()
    if meta.get("format") != FORMAT or meta.get("version") != FORMAT_VERSION:
        raise ValueError(f"{path}: not a {FORMAT} v{FORMAT_VERSION} file")
    model = build(meta["architecture"], json.loads(meta["config"]))
    model.load_state_dict(load_file(str(path)))
    model.eval()
    return model, meta


def cv_window_of(meta: dict) -> int:
    """K of a model's constant-velocity base (0: hold), from its metadata."""
    return int(meta.get("cv_window", "0"))


def predict(model: torch.nn.Module, windows: np.ndarray, scale: float, cv_window: int = 0) -> np.ndarray:
    """θ̂(t+1..t+m) (N, m, C) float64 for raw windows (N, r, C) float64."""
    x, _ = normalise(windows, scale)
    with torch.no_grad():
        y = model(torch.from_numpy(x)).numpy()
    return denormalise(y, baseline(windows, y.shape[1], cv_window), scale)


def golden_windows(n: int, r: int, seed: int = 7, channels: int = 1) -> np.ndarray:
    """Deterministic, varied raw windows (n, r, C): offsets, ramps, curves, steps, noise, each channel its own."""
    rng = np.random.default_rng(seed)
    t = np.arange(r, dtype=np.float64)
    out = np.empty((n, r, channels))
    for i in range(n):
        for c in range(channels):
            off = rng.uniform(-3.0, 3.0)
            slope = rng.uniform(-0.02, 0.02)
            curv = rng.uniform(-5e-4, 5e-4)
            w = off + slope * t + curv * t**2 + rng.normal(0, rng.choice([0.0, 1e-3, 1e-2]), r)
            if (i + c) % 5 == 4:
                w[r // 2 :] += rng.uniform(-0.1, 0.1)
            out[i, :, c] = w
    return out


def write_golden(model_path: str | Path, out_path: str | Path, n: int = 16) -> dict:
    """Writes golden input windows and the PyTorch predictions for ``model_path``.

    One channel: ``windows`` (n, r) and ``predictions`` (n, m); C channels:
    (n, r, C) and (n, m, C) (``channels`` says which)."""
    model, meta = load_model(model_path)
    r, scale, c = int(meta["r"]), float(meta["scale"]), int(meta["channels"])
    w = golden_windows(n, r, channels=c)
    p = predict(model, w, scale, cv_window_of(meta))
    doc = {
        "model": Path(model_path).name,
        "architecture": meta["architecture"],
        "channels": c,
        "note": "windows[i] = θ(t-r+1..=t) (per channel where channels > 1); predictions[i][k-1] = θ̂(t+k), "
        "PyTorch float32 forward pass with the normalisation of telehand_train.normalise. "
        "Regenerate: python -m telehand_train.export --golden",
        "torch_version": torch.__version__,
        "windows": (w[..., 0] if c == 1 else w).tolist(),
        "predictions": (p[..., 0] if c == 1 else p).tolist(),
    }
    Path(out_path).write_text(json.dumps(doc, indent=1) + "\n")
    return doc


def main() -> None:
    import argparse

    ap = argparse.ArgumentParser(description="write golden vectors for the shipped models")
    ap.add_argument("--models", default="models")
    ap.add_argument("--golden", action="store_true", help="(re)write models/golden_*.json")
    a = ap.parse_args()
    torch.set_num_threads(1)
    for arch in ("attention_cnn", "lstm"):
        src = Path(a.models) / f"{arch}.safetensors"
        if src.exists():
            write_golden(src, Path(a.models) / f"golden_{arch}.json")
            print("wrote", Path(a.models) / f"golden_{arch}.json")


if __name__ == "__main__":
    main()
