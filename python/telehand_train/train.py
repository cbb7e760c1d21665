"""Training CLI: ``python -m telehand_train.train``.

Examples::

    # the paper's model on the glove dataset, exported to models/
    python -m telehand_train.train --arch attention_cnn --dataset data/glove.safetensors \
        --out models/attention_cnn.safetensors
    # the LSTM benchmark with its hyper-parameter grid (picked by validation loss)
    python -m telehand_train.train --arch lstm --grid --dataset data/glove.safetensors \
        --out models/lstm.safetensors

Defaults follow the paper: Adam, MSE, batch 16, lr 1e-4, 200 epochs - with
early stopping on validation loss (``--patience``) and the best-validation
weights kept. ``--stride`` / ``--max-windows`` cap the number of training
windows so a run fits a small CPU budget. Seeds are fixed
(``torch.manual_seed``, numpy, deterministic algorithms); one to two
threads (``--threads``).
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import time
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from .data import file_hash, load_glove_dataset, series, standin_sequences, windows
from .export import save_model
from .models import AttentionCnnConfig, LstmConfig, build, zero_output
from .normalise import baseline, normalise, normalise_target


def seed_everything(seed: int) -> None:
    """Fixes every random source used here."""
    import random

    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)
    torch.use_deterministic_algorithms(True)


def subsample(x: np.ndarray, y: np.ndarray, cap: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """At most ``cap`` windows, picked deterministically."""
    if cap and len(x) > cap:
        idx = np.sort(np.random.default_rng(seed).choice(len(x), cap, replace=False))
        return x[idx], y[idx]
    return x, y


def val_loss(model, xva_t, yva_t, loss_fn) -> float:
    """Mean validation loss, in chunks."""
    model.eval()
    with torch.no_grad():
        return sum(
            loss_fn(model(xva_t[i : i + 4096]), yva_t[i : i + 4096]).item() * len(xva_t[i : i + 4096])
            for i in range(0, len(xva_t), 4096)
        ) / len(xva_t)


class WeightedMse(torch.nn.Module):
    """MSE with a weight per output (lookahead k, channel c): ``mean(w * (y - t)²)``."""

    def __init__(self, weights: np.ndarray):
        super().__init__()
        self.w = torch.from_numpy(np.asarray(weights, dtype=np.float32))

    def forward(self, y: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        return torch.mean(self.w * (y - t) ** 2)


def lookahead_weights(y_n: np.ndarray) -> np.ndarray:
    """Per-lookahead loss weights (m, C): the inverse of the base's residual
    MSE at each lookahead, scaled to mean 1. Without them the normalised MSE
    is all long lookaheads (the residual at m = 20 is ~20 times that at
    m = 1) and the network neglects the short ones, where the simple
    predictors are hardest to beat."""
    w = 1.0 / np.maximum(np.mean(y_n.astype(np.float64) ** 2, axis=0), 1e-12)
    return w / w.mean()


def fit(model, xtr, ytr, xva, yva, *, epochs, batch, lr, patience, seed, desc="train", progress=True,
        max_seconds=0.0, loss_fn=None):
    """Adam + MSE with early stopping; returns (history, best_epoch, best_val). Leaves the best weights in ``model``.

    The model is scored on validation before the first epoch too (epoch 0: for
    a residual model with a zeroed output layer, the simple base itself), and
    that state is kept if no epoch beats it. ``max_seconds`` (0: none) stops
    at the first batch past it (the last epoch then partial: ``hist["epochs"]``
    counts epochs as a fraction).
    """
    g = torch.Generator().manual_seed(seed)
    xtr_t, ytr_t = torch.from_numpy(xtr), torch.from_numpy(ytr)
    xva_t, yva_t = torch.from_numpy(xva), torch.from_numpy(yva)
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    loss_fn = loss_fn or torch.nn.MSELoss()
    t0 = time.time()
    best = val_loss(model, xva_t, yva_t, loss_fn)
    best_state, best_epoch, bad = {k: t.clone() for k, t in model.state_dict().items()}, -1, 0
    hist = {"train": [], "val": [], "val_initial": best, "epoch_seconds": [], "stopped": "max_epochs", "epochs": 0.0}
    for ep in range(epochs):
        model.train()
        te = time.time()
        perm = torch.randperm(len(xtr_t), generator=g)
        tot, n = 0.0, 0
        bar = tqdm(range(0, len(perm), batch), desc=f"{desc} epoch {ep + 1}/{epochs}", leave=False, disable=not progress)
        out_of_time = False
        for i in bar:
            idx = perm[i : i + batch]
            opt.zero_grad()
            loss = loss_fn(model(xtr_t[idx]), ytr_t[idx])
            loss.backward()
            opt.step()
            tot += loss.item() * len(idx)
            n += len(idx)
            if max_seconds and time.time() - t0 > max_seconds:
                out_of_time = True
                break
        hist["epochs"] = ep + n / len(perm)
        v = val_loss(model, xva_t, yva_t, loss_fn)
        hist["train"].append(tot / n)
        hist["val"].append(v)
        hist["epoch_seconds"].append(round(time.time() - te, 1))
        print(f"{desc} epoch {ep + 1}: train {tot / n:.5g} val {v:.5g} ({time.time() - te:.0f} s)", flush=True)
        if v < best:
            best, best_epoch, bad = v, ep, 0
            best_state = {k: t.clone() for k, t in model.state_dict().items()}
        else:
            bad += 1
            if bad >= patience:
                hist["stopped"] = "early_stopping"
                break
        if out_of_time or (max_seconds and time.time() - t0 > max_seconds):
            hist["stopped"] = "max_seconds"
            break
    model.load_state_dict(best_state)
    return hist, best_epoch, best


def gate_lookaheads(model, xva, yva) -> list[list[int]]:
    """The per-lookahead choice on validation: every output (lookahead k,
    channel c) whose validation MSE is not below that of the simple base
    (output zero) gets its output-layer row zeroed, so the model predicts
    exactly the base there. Returns the [k, c] pairs (k from 1) gated."""
    model.eval()
    with torch.no_grad():
        y = torch.cat([model(torch.from_numpy(xva[i : i + 4096])) for i in range(0, len(xva), 4096)]).numpy()
    t = yva.astype(np.float64)
    mse_model = np.mean((y - t) ** 2, axis=0)  # (m, C)
    mse_base = np.mean(t**2, axis=0)
    m, c = mse_model.shape
    gated = [[k + 1, ch] for k in range(m) for ch in range(c) if mse_model[k, ch] >= mse_base[k, ch]]
    layer = model.output_layer()
    with torch.no_grad():
        for k1, ch in gated:
            row = (k1 - 1) * c + ch
            layer.weight[row].zero_()
            layer.bias[row] = 0.0
    return gated


def tune_cv_window(xva: np.ndarray, yva: np.ndarray, m: int, candidates=(2, 3, 4, 6, 8, 12, 16)) -> int:
    """The constant-velocity window K whose validation MSE, relative to the
    best window's at each lookahead, is least on average over the m
    lookaheads (and the channels).

    Each lookahead counts alike, as in the loss (:func:`lookahead_weights`).
    A plain average of the MSE is all long lookaheads, whose errors are
    hundreds of times the short ones': over a 40-sample horizon it picks a
    long, smooth window that is poor at the short lookaheads the daemon
    mostly asks for (a lag of 20-50 ms is m = 2-5)."""
    mse = np.stack([np.mean((baseline(xva, m, k) - yva) ** 2, axis=0) for k in candidates])  # (K, m, C)
    excess = mse / np.maximum(mse.min(axis=0), 1e-300)
    return int(candidates[int(np.argmin(excess.mean(axis=(1, 2))))])


def plot_history(hist: dict, path: Path, title: str) -> None:
    """The loss-curve plot (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.semilogy(np.arange(1, len(hist["train"]) + 1), hist["train"], label="train")
    ax.semilogy(np.arange(1, len(hist["val"]) + 1), hist["val"], label="validation")
    ax.set_xlabel("epoch")
    ax.set_ylabel("MSE (normalised)")
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--arch", choices=["attention_cnn", "lstm"], default="attention_cnn")
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--dataset", nargs="+", help="glove dataset(s) (.safetensors, crates/glove/DATASET.md); "
                     "several (e.g. one per motion family) are pooled split by split")
    src.add_argument("--standin", action="store_true", help="TEST-ONLY stand-in data (smoke runs)")
    ap.add_argument("--signal", default="theta_est", help="dataset tensor to train on")
    ap.add_argument("--axes", choices=["all", "motion", "channels"], default="motion",
                    help="motion: each sequence's rotation axis (default, as DATASET.md); all: every axis as its own "
                    "series; channels: the three axes as 3 input/output channels (train-side only: the Rust "
                    "Predictor runs single-channel models)")
    ap.add_argument("--out", required=True, help="output .safetensors")
    ap.add_argument("--epochs", type=int, default=200)
    ap.add_argument("--patience", type=int, default=10)
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--lr", type=float, default=1e-4)
    ap.add_argument("--stride", type=int, default=1, help="training window stride")
    ap.add_argument("--max-windows", type=int, default=0, help="cap on training windows (0 = none)")
    ap.add_argument("--max-val-windows", type=int, default=20000)
    ap.add_argument("--max-step-rms", type=float, default=0.05,
                    help="drop training/validation series whose sample-to-sample RMS step exceeds this (rad); "
                    "estimator glitches, see docs/predictor.md (0 = keep all)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--r", type=int, default=20)
    ap.add_argument("--m", type=int, default=20)
    ap.add_argument("--d-model", type=int, default=16)
    ap.add_argument("--heads", type=int, default=2)
    ap.add_argument("--ff", type=int, default=16)
    ap.add_argument("--kernel", type=int, default=3)
    ap.add_argument("--blocks", type=int, default=2)
    ap.add_argument("--dense", type=int, default=32, help="attention-CNN hidden dense width")
    ap.add_argument("--hidden", type=int, nargs="+", default=[32], help="LSTM hidden size(s)")
    ap.add_argument("--layers", type=int, nargs="+", default=[1], help="LSTM layer count(s)")
    ap.add_argument("--lrs", type=float, nargs="+", help="learning rates for --grid (default: --lr)")
    ap.add_argument("--grid", action="store_true", help="grid over --hidden x --layers x --lrs, pick by val loss")
    ap.add_argument("--cv-window", type=int, default=-1,
                    help="the network learns a residual over constant velocity over the last K samples "
                    "(normalisation relative_last_cv); 0: over hold (relative_last); -1 (default): K tuned on validation")
    ap.add_argument("--init", choices=["zero-output", "random"], default="zero-output",
                    help="zero-output (default): the output layer starts at zero, so training starts from the base")
    ap.add_argument("--no-gate", action="store_true",
                    help="keep every lookahead's output (default: outputs not better than the base on validation "
                    "are zeroed, see gate_lookaheads)")
    ap.add_argument("--loss", choices=["per-lookahead", "mse"], default="per-lookahead",
                    help="per-lookahead (default): MSE weighted by 1 / the base's residual MSE at each lookahead "
                    "(lookahead_weights); mse: plain MSE of the normalised targets (the paper's)")
    ap.add_argument("--max-seconds", type=float, default=0.0, help="wall-clock budget per run (0: none)")
    ap.add_argument("--no-progress", action="store_true")
    a = ap.parse_args(argv)

    torch.set_num_threads(a.threads)
    seed_everything(a.seed)
    t0 = time.time()
    if a.standin:
        tr_s, va_s = standin_sequences(40, seed=1), standin_sequences(10, seed=2)
        data_hash, data = "standin", {"file": "standin (test-only)", "signal": "standin"}
    else:
        tr_s, va_s = [], []
        for path in a.dataset:
            ds = load_glove_dataset(path, a.signal)
            tr_s += series(ds["train"], a.axes)
            va_s += series(ds["val"], a.axes)
        if a.max_step_rms:
            def clean(ss):
                keep = [s for s in ss if np.sqrt(np.mean(np.diff(s, axis=0) ** 2)) <= a.max_step_rms]
                return keep, len(ss) - len(keep)
            (tr_s, dtr), (va_s, dva) = clean(tr_s), clean(va_s)
            print(f"dropped {dtr} training and {dva} validation series with RMS step > {a.max_step_rms} rad")
        hashes = [file_hash(p) for p in a.dataset]
        data_hash = hashes[0] if len(hashes) == 1 else "sha256:" + hashlib.sha256(" ".join(hashes).encode()).hexdigest()
        data = {"file": " ".join(Path(p).name for p in a.dataset), "signal": a.signal,
                "files": [{"name": Path(p).name, "sha256": h} for p, h in zip(a.dataset, hashes)]}
    data.update(axes=a.axes, stride=a.stride, max_windows=a.max_windows, max_step_rms=a.max_step_rms,
                train_series=len(tr_s), val_series=len(va_s))
    xtr, ytr = windows(tr_s, a.r, a.m, a.stride)
    xtr, ytr = subsample(xtr, ytr, a.max_windows, a.seed)
    xva, yva = windows(va_s, a.r, a.m, 1)
    xva, yva = subsample(xva, yva, a.max_val_windows, a.seed + 1)
    cv_window = tune_cv_window(xva, yva, a.m) if a.cv_window < 0 else a.cv_window
    btr, bva = baseline(xtr, a.m, cv_window), baseline(xva, a.m, cv_window)
    # fixed scale: RMS of θ(t+m) - b(t+m) over the training windows (3 significant digits)
    scale = float(f"{np.sqrt(np.mean((ytr[:, -1, :] - btr[:, -1, :]) ** 2)):.3g}") or 1.0
    channels = xtr.shape[2]
    xtr_n, _ = normalise(xtr, scale)
    ytr_n = normalise_target(ytr, btr, scale)
    xva_n, _ = normalise(xva, scale)
    yva_n = normalise_target(yva, bva, scale)
    del btr, bva
    weights = lookahead_weights(ytr_n) if a.loss == "per-lookahead" else np.ones(ytr_n.shape[1:])
    loss_fn = WeightedMse(weights)
    print(f"{len(xtr_n)} training windows, {len(xva_n)} validation windows, cv_window {cv_window}, scale {scale} rad",
          flush=True)

    if a.arch == "attention_cnn":
        grid = [
            (AttentionCnnConfig(a.r, a.m, channels, a.d_model, a.heads, a.ff, a.kernel, a.blocks, a.dense).to_dict(), lr)
            for lr in (a.lrs or [a.lr])
        ]
    else:
        grid = [
            (LstmConfig(a.r, a.m, channels, h, n).to_dict(), lr)
            for h, n, lr in itertools.product(a.hidden, a.layers, a.lrs or [a.lr])
        ]
    if not a.grid:
        grid = grid[:1]
    results, best = [], None
    for cfg, lr in grid:
        seed_everything(a.seed)
        model = build(a.arch, cfg)
        if a.init == "zero-output":
            zero_output(model)
        t1 = time.time()
        desc = f"{a.arch} {json.dumps(cfg, sort_keys=True)} lr={lr}"
        hist, best_epoch, val = fit(
            model, xtr_n, ytr_n, xva_n, yva_n, epochs=a.epochs, batch=a.batch, lr=lr,
            patience=a.patience, seed=a.seed, desc=a.arch, progress=not a.no_progress, max_seconds=a.max_seconds,
            loss_fn=loss_fn,
        )
        res = {"config": cfg, "lr": lr, "best_val": val, "best_epoch": best_epoch + 1,
               "epochs_run": len(hist["val"]), "seconds": round(time.time() - t1, 1),
               "val_initial": hist["val_initial"], "stopped": hist["stopped"], "epochs": round(hist["epochs"], 3),
               "params": sum(p.numel() for p in model.parameters())}
        print("result", json.dumps(res, sort_keys=True), flush=True)
        results.append(res)
        if best is None or val < best[0]:
            best = (val, model, hist, res)

    val, model, hist, res = best
    gated = [] if a.no_gate else gate_lookaheads(model, xva_n, yva_n)
    val = val_loss(model, torch.from_numpy(xva_n), torch.from_numpy(yva_n), loss_fn)
    print(f"gated (k, channel) to the base: {gated}; validation {val:.5g} (base {hist['val_initial']:.5g})")
    out = Path(a.out)
    training = {
        "optimiser": "Adam", "loss": a.loss, "loss_weights": np.asarray(weights, dtype=float).tolist(), "batch": a.batch, "lr": res["lr"],
        "max_epochs": a.epochs, "patience": a.patience, "epochs_run": res["epochs_run"],
        "max_seconds": a.max_seconds, "stopped": res["stopped"], "epochs": res["epochs"], "epoch_seconds": hist["epoch_seconds"],
        "init": a.init, "cv_window": cv_window, "gated_lookaheads": gated,
        "val_mse_normalised_base": hist["val_initial"], "history": {"train": hist["train"], "val": hist["val"]},
        "best_epoch": res["best_epoch"], "best_val_mse_normalised": val,
        "best_val_mse_rad2": val_loss(model, torch.from_numpy(xva_n), torch.from_numpy(yva_n), torch.nn.MSELoss())
        * scale**2, "train_windows": len(xtr_n), "val_windows": len(xva_n),
        "seed": a.seed, "threads": a.threads, "torch": torch.__version__,
        "grid": results if len(results) > 1 else None, "seconds_total": round(time.time() - t0, 1),
    }
    save_model(model, out, scale, data, training, data_hash, cv_window)
    plot_history(hist, out.with_name(out.stem + "_loss.png"), f"{a.arch}: loss per epoch")
    out.with_name(out.stem + "_training.json").write_text(json.dumps(training, indent=1, sort_keys=True) + "\n")
    print(f"wrote {out} (best val {val:.5g} at epoch {res['best_epoch']})")


if __name__ == "__main__":
    main()
