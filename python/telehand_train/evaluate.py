"""The results table and plot, in one command::

    PYTHONPATH=python .venv/bin/python -m telehand_train.evaluate

Runs the Rust predictors (``cargo run -p telehand-predictor --release
--example evaluate``: what the daemon runs, not the PyTorch models) on the
test split of the training motion families and on the held-out family,
for the shipped models and every seed of every protocol under
``models/runs``, which writes ``docs/predictor-results.md`` and the
trajectories CSV, then draws ``docs/predictor-trajectories.png`` (predicted
vs true θ of one test sequence for lookaheads m = 1, 10, 20, 40).
"""

from __future__ import annotations

import argparse
import csv
import subprocess
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]


def plot(csv_path: Path, png: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with open(csv_path) as f:
        rows = list(csv.reader(f))
    head, data = rows[0], rows[1:]
    col = {h: i for i, h in enumerate(head)}
    num = np.array([[float(v) if v else np.nan for v in r] for r in data])
    t, truth = num[:, col["t_s"]], num[:, col["truth"]]
    # baselines first, learned models on top
    styles = {"constant-velocity": ("C2", ":"), "kalman-ca": ("C3", "-."), "lstm": ("C1", "--"), "attention-cnn": ("C0", "-")}
    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    for ax, m in zip(axes, [1, 10, 20, 40]):
        ax.plot(t, truth, color="0.6", lw=2.2, label="θ (estimated; the target)")
        for name, (c, ls) in styles.items():
            key = f"{name}@{m}"
            if key in col:
                ax.plot(t, num[:, col[key]], color=c, ls=ls, lw=1.0, label=name)
        ax.set_ylabel("θ (rad)")
        ax.set_title(f"lookahead m = {m} ({10 * m} ms): prediction made at t − m, shown at t", fontsize=9)
    axes[0].legend(fontsize=8, ncol=5, loc="upper left")
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dataset", nargs="+", default=["data/dataset.safetensors", "data/dataset-sines.safetensors"],
                    help="datasets of the training motion families (their validation split tunes the baselines)")
    ap.add_argument("--heldout", nargs="*", default=["data/dataset-via-points.safetensors"],
                    help="datasets of motion families never trained on")
    ap.add_argument("--models", default="models")
    ap.add_argument("--runs", default="models/runs", help="<protocol>/<arch>-s<seed>.safetensors of every training run")
    ap.add_argument("--out", default="docs/predictor-results.md")
    ap.add_argument("--csv", default="docs/predictor-trajectories.csv")
    ap.add_argument("--png", default="docs/predictor-trajectories.png")
    ap.add_argument("--show", type=int, default=0, help="test sequence to plot")
    a = ap.parse_args(argv)
    cmd = ["cargo", "run", "-q", "-p", "telehand-predictor", "--release", "--example", "evaluate", "--",
           "--dataset", *a.dataset, *(["--heldout", *a.heldout] if a.heldout else []), "--models", a.models,
           "--runs", a.runs, "--out", a.out, "--csv", a.csv, "--show", str(a.show)]
    subprocess.run(cmd, check=True, cwd=ROOT)
    plot(ROOT / a.csv, ROOT / a.png)
    md = ROOT / a.out
    md.write_text(md.read_text() + f"\n![predicted vs true](predictor-trajectories.png)\n\n"
                  f"Plot: `{Path(a.png).name}` (test sequence {a.show}), drawn from `{Path(a.csv).name}`.\n")
    print("wrote", a.png)


if __name__ == "__main__":
    main()
