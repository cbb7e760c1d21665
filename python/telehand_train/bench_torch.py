"""PyTorch eager timing of the shipped models, batch 1, one thread, for
BENCHMARKS.md (beside ``cargo bench -p telehand-predictor --bench predict``)::

    .venv/bin/python -m telehand_train.bench_torch

Times one prediction = normalise the window + forward pass + denormalise,
the same work the Rust ``push + predict`` does, under ``torch.no_grad()``
(and separately ``torch.inference_mode()``), median of repeated runs.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import torch

from .export import load_model
from .normalise import denormalise, normalise


def time_model(model, scale: float, r: int, n: int, mode, channels: int = 1) -> tuple[float, float]:
    """(median wall, median CPU) seconds per prediction (all channels at once)."""
    w = np.cumsum(np.random.default_rng(0).normal(0, 0.01, (1, r, channels)), axis=1)
    with mode():
        for _ in range(50):
            x, last = normalise(w, scale)
            denormalise(model(torch.from_numpy(x)).numpy(), last, scale)
        reps, cpu = [], []
        for _ in range(7):
            t0, c0 = time.perf_counter(), time.process_time()
            for _ in range(n):
                x, last = normalise(w, scale)
                denormalise(model(torch.from_numpy(x)).numpy(), last, scale)
            reps.append((time.perf_counter() - t0) / n)
            cpu.append((time.process_time() - c0) / n)
    return float(np.median(reps)), float(np.median(cpu))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--models", default="models")
    ap.add_argument("-n", type=int, default=2000)
    a = ap.parse_args(argv)
    torch.set_num_threads(1)
    print(f"torch {torch.__version__}, threads {torch.get_num_threads()}, batch 1")
    for arch in ("attention_cnn", "lstm"):
        model, meta = load_model(Path(a.models) / f"{arch}.safetensors")
        r, scale, ch = int(meta["r"]), float(meta["scale"]), int(meta["channels"])
        for label, mode in (("no_grad", torch.no_grad), ("inference_mode", torch.inference_mode)):
            t, c = time_model(model, scale, r, a.n, mode, ch)
            print(f"{arch:14s} {label:15s} wall {t * 1e6:8.1f} us/prediction, CPU {c * 1e6:8.1f} us/prediction")


if __name__ == "__main__":
    main()
