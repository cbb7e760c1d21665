"""Binding-call overhead: frame forward kinematics of the Allegro hand
through Python vs the Rust criterion figure, measured in the same run; and
how much a Python thread runs while a long batch call runs in Rust (the GIL
is released: python/tests/test_bindings.py checks that it runs at all).

    python -m telehand.bench [--rust]    # --rust also runs `cargo bench -p telehand-benches --bench kinematics`
"""

from __future__ import annotations

import argparse
import re
import subprocess
import threading
import time

import numpy as np

import telehand as th


def per_call(fn, n: int) -> float:
    for _ in range(min(n, 1000)):
        fn()
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def python_figures(n: int = 20000) -> dict[str, float]:
    model = th.Model.from_urdf(th.ALLEGRO_URDF)
    data = th.Data(model)
    q = model.neutral()
    fid = model.frame_id("index_tip")
    z = np.zeros(16)
    th.frames_forward_kinematics(model, data, q)
    out = {
        "frames_forward_kinematics": per_call(lambda: th.frames_forward_kinematics(model, data, q), n),
        "frame_jacobian": per_call(lambda: th.frame_jacobian(model, data, fid), n),
        "rnea": per_call(lambda: th.rnea(model, data, q, z, z), n),
        "crba": per_call(lambda: th.crba(model, data, q), n),
    }
    qs = np.tile(q, (n, 1))
    t0 = time.perf_counter()
    th.frame_placements_batch(model, fid, qs)
    out["frame_placements_batch (per row)"] = (time.perf_counter() - t0) / n
    return out


def gil_figures(rows: int = 400_000) -> dict[str, float]:
    """A ticker thread's turns per ms (sleeping 1 ms each) while idle and
    during one `frame_placements_batch` of `rows` rows, and the batch's time."""
    model = th.Model.from_urdf(th.ALLEGRO_URDF)
    qs = np.tile(model.neutral(), (rows, 1))
    ticks: list[float] = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=ticker)
    t.start()
    try:
        n0, t0 = len(ticks), time.perf_counter()
        time.sleep(0.2)
        idle = (len(ticks) - n0) / ((time.perf_counter() - t0) * 1e3)
        n0, t0 = len(ticks), time.perf_counter()
        th.frame_placements_batch(model, model.frame_id("index_tip"), qs)
        dt = time.perf_counter() - t0
        during = (len(ticks) - n0) / (dt * 1e3)
    finally:
        stop.set()
        t.join()
    return {"ticker turns/ms idle": idle, "ticker turns/ms during the batch": during, "batch ms": dt * 1e3}


def rust_figures() -> dict[str, float]:
    r = subprocess.run(
        ["cargo", "bench", "-p", "telehand-benches", "--bench", "kinematics", "--", "--noplot"],
        capture_output=True, text=True, cwd=th.REPO_ROOT,
    )
    text = r.stdout + r.stderr
    out = {}
    unit = {"ns": 1e-9, "µs": 1e-6, "us": 1e-6, "ms": 1e-3}
    for m in re.finditer(r"^(\S+)\s*\n?\s*time:\s*\[\S+ \S+ (\S+) (\S+) ", text, re.M):
        out[m.group(1)] = float(m.group(2)) * unit[m.group(3)]
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rust", action="store_true")
    args = ap.parse_args()
    py = python_figures()
    for k, v in py.items():
        print(f"python {k:36s} {v * 1e6:8.3f} µs")
    for k, v in gil_figures().items():
        print(f"gil    {k:36s} {v:8.2f}")
    if args.rust:
        for k, v in rust_figures().items():
            print(f"rust   {k:36s} {v * 1e6:8.3f} µs")


if __name__ == "__main__":
    main()
