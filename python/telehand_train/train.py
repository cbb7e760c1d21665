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
import itertools
import json
import time
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from .data import file_hash, load_glove_dataset, series, standin_sequences, windows
from .export import save_model
from .models import AttentionCnnConfig, LstmConfig, build
from .normalise import normalise, normalise_target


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


def fit(model, xtr, ytr, xva, yva, *, epochs, batch, lr, patience, seed, desc="train", progress=True):
    """Adam + MSE with early stopping; returns (history, best_epoch, best_val). Leaves the best weights in ``model``."""
    g = torch.Generator().manual_seed(seed)
    xtr_t, ytr_t = torch.from_numpy(xtr), torch.from_numpy(ytr)
    xva_t, yva_t = torch.from_numpy(xva), torch.from_numpy(yva)
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    loss_fn = torch.nn.MSELoss()
    best, best_state, best_epoch, bad = float("inf"), None, -1, 0
    hist = {"train": [], "val": []}
    for ep in range(epochs):
        model.train()
        perm = torch.randperm(len(xtr_t), generator=g)
        tot, n = 0.0, 0
        bar = tqdm(range(0, len(perm), batch), desc=f"{desc} epoch {ep + 1}/{epochs}", leave=False, disable=not progress)
        for i in bar:
            idx = perm[i : i + batch]
            opt.zero_grad()
            loss = loss_fn(model(xtr_t[idx]), ytr_t[idx])
            loss.backward()
            opt.step()
            tot += loss.item() * len(idx)
            n += len(idx)
        model.eval()
        with torch.no_grad():
            v = sum(
                loss_fn(model(xva_t[i : i + 4096]), yva_t[i : i + 4096]).item() * len(xva_t[i : i + 4096])
                for i in range(0, len(xva_t), 4096)
            ) / len(xva_t)
        hist["train"].append(tot / n)
        hist["val"].append(v)
        if progress:
            tqdm.write(f"{desc} epoch {ep + 1}: train {tot / n:.5g} val {v:.5g}")
        if v < best:
            best, best_epoch, bad = v, ep, 0
            best_state = {k: t.clone() for k, t in model.state_dict().items()}
        else:
            bad += 1
            if bad >= patience:
                break
    model.load_state_dict(best_state)
    return hist, best_epoch, best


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
    src.add_argument("--dataset", help="glove dataset (.safetensors, crates/glove/DATASET.md)")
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
    ap.add_argument("--no-progress", action="store_true")
    a = ap.parse_args(argv)

    torch.set_num_threads(a.threads)
    seed_everything(a.seed)
    t0 = time.time()
    if a.standin:
        tr_s, va_s = standin_sequences(40, seed=1), standin_sequences(10, seed=2)
        data_hash, data = "standin", {"file": "standin (test-only)", "signal": "standin"}
    else:
        ds = load_glove_dataset(a.dataset, a.signal)
        tr_s, va_s = series(ds["train"], a.axes), series(ds["val"], a.axes)
        if a.max_step_rms:
            def clean(ss):
                keep = [s for s in ss if np.sqrt(np.mean(np.diff(s, axis=0) ** 2)) <= a.max_step_rms]
                return keep, len(ss) - len(keep)
            (tr_s, dtr), (va_s, dva) = clean(tr_s), clean(va_s)
            print(f"dropped {dtr} training and {dva} validation series with RMS step > {a.max_step_rms} rad")
        data_hash, data = file_hash(a.dataset), {"file": Path(a.dataset).name, "signal": a.signal}
    data.update(axes=a.axes, stride=a.stride, max_windows=a.max_windows, max_step_rms=a.max_step_rms,
                train_series=len(tr_s), val_series=len(va_s))
    xtr, ytr = windows(tr_s, a.r, a.m, a.stride)
    xtr, ytr = subsample(xtr, ytr, a.max_windows, a.seed)
    xva, yva = windows(va_s, a.r, a.m, 1)
    xva, yva = subsample(xva, yva, a.max_val_windows, a.seed + 1)
    # fixed scale: RMS of θ(t+m) - θ(t) over the training windows (3 significant digits)
    scale = float(f"{np.sqrt(np.mean((ytr[:, -1, :] - xtr[:, -1, :]) ** 2)):.3g}") or 1.0
    channels = xtr.shape[2]
    xtr_n, last = normalise(xtr, scale)
    ytr_n = normalise_target(ytr, last, scale)
    xva_n, lastv = normalise(xva, scale)
    yva_n = normalise_target(yva, lastv, scale)
    print(f"{len(xtr_n)} training windows, {len(xva_n)} validation windows, scale {scale} rad")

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
        t1 = time.time()
        desc = f"{a.arch} {json.dumps(cfg, sort_keys=True)} lr={lr}"
        hist, best_epoch, val = fit(
            model, xtr_n, ytr_n, xva_n, yva_n, epochs=a.epochs, batch=a.batch, lr=lr,
            patience=a.patience, seed=a.seed, desc=a.arch, progress=not a.no_progress,
        )
        res = {"config": cfg, "lr": lr, "best_val": val, "best_epoch": best_epoch + 1,
               "epochs_run": len(hist["val"]), "seconds": round(time.time() - t1, 1),
               "params": sum(p.numel() for p in model.parameters())}
        print("result", json.dumps(res, sort_keys=True), flush=True)
        results.append(res)
        if best is None or val < best[0]:
            best = (val, model, hist, res)

    val, model, hist, res = best
    out = Path(a.out)
    training = {
        "optimiser": "Adam", "loss": "MSE (normalised)", "batch": a.batch, "lr": res["lr"],
        "max_epochs": a.epochs, "patience": a.patience, "epochs_run": res["epochs_run"],
        "best_epoch": res["best_epoch"], "best_val_mse_normalised": val,
        "best_val_mse_rad2": val * scale**2, "train_windows": len(xtr_n), "val_windows": len(xva_n),
        "seed": a.seed, "threads": a.threads, "torch": torch.__version__,
        "grid": results if len(results) > 1 else None, "seconds_total": round(time.time() - t0, 1),
    }
    save_model(model, out, scale, data, training, data_hash)
    plot_history(hist, out.with_name(out.stem + "_loss.png"), f"{a.arch}: loss per epoch")
    out.with_name(out.stem + "_training.json").write_text(json.dumps(training, indent=1, sort_keys=True) + "\n")
    print(f"wrote {out} (best val {val:.5g} at epoch {res['best_epoch']})")


if __name__ == "__main__":
    main()
