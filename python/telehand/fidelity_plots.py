"""Plots of `teleopd eval` (docs/fidelity.md): object vs operator over time
for a few runs, and gain and lag per axis as bars.

    python python/telehand/fidelity_plots.py docs/fidelity.csv docs/fidelity-traces.csv docs
"""

from __future__ import annotations

import csv
import sys
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(runs_csv: str, traces_csv: str, out_dir: str) -> None:
    out = Path(out_dir)
    runs = list(csv.DictReader(open(runs_csv)))
    traces: dict[str, dict[str, list[tuple[float, float]]]] = defaultdict(lambda: defaultdict(list))
    labels = {}
    for r in csv.DictReader(open(traces_csv)):
        traces[r["run"]][r["series"]].append((float(r["t"]), float(r["value"])))
        labels[r["run"]] = r["label"]

    fig, axes = plt.subplots(len(traces), 1, figsize=(8, 2.2 * max(1, len(traces))), sharex=True, squeeze=False)
    for ax, (run, series) in zip(axes[:, 0], traces.items()):
        for name, style in (("operator", "k-"), ("robot", "C1-")):
            t, v = np.array(series[name]).T
            ax.plot(t, v, style, lw=1.2, label=f"{name}'s object")
        ax.set_title(labels[run], fontsize=9)
        ax.set_ylabel("rad")
        ax.legend(fontsize=8, loc="upper left")
    axes[-1, 0].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(out / "fidelity-traces.png", dpi=90)

    # Gain and lag per axis, by (estimator, link, predictor): medians with
    # the 10-90 % range.
    groups = sorted({(r["variant"], r["link"], r["predictor"]) for r in runs})
    fig, (g_ax, l_ax) = plt.subplots(1, 2, figsize=(12, 4))
    width = 0.8 / max(1, len(groups))
    for gi, g in enumerate(groups):
        for ai, axis in enumerate("xyz"):
            sel = [r for r in runs if (r["variant"], r["link"], r["predictor"]) == g and r["axis"] == axis]
            if not sel:
                continue
            for ax, key in ((g_ax, "gain"), (l_ax, "lag_ms")):
                v = np.array([float(r[key]) for r in sel])
                med, lo, hi = np.median(v), np.percentile(v, 10), np.percentile(v, 90)
                x = ai + gi * width
                ax.bar(x, med, width, color=f"C{gi}", label=" / ".join(g) if ai == 0 else None)
                ax.errorbar(x, med, yerr=[[med - lo], [hi - med]], color="k", lw=0.8, capsize=2)
    for ax, title in ((g_ax, "gain k (1 = turns as far)"), (l_ax, "lag (ms)")):
        ax.set_xticks([i + 0.4 - width / 2 for i in range(3)], ["x", "y", "z"])
        ax.set_title(title)
    g_ax.axhspan(0.9, 1.1, color="g", alpha=0.1)
    l_ax.axhline(15, color="g", lw=0.8)
    g_ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(out / "fidelity-bars.png", dpi=90)
    print(f"wrote {out / 'fidelity-traces.png'}, {out / 'fidelity-bars.png'}")


if __name__ == "__main__":
    main(*sys.argv[1:4])
