"""The operator's view on MuJoCo: the twelve objects O1-O12 about x, y and z
through the whole pipeline (`telehand.sim.pipeline.teleoperate`: operator ->
teleopd's master (glove estimator with the shipped calibration, predictor)
-> its link -> its slave (the Rust controller) -> MuJoCo), scored against the operator's true rotation
with the fit of `teleopd eval` (docs/fidelity.md).

    python -m telehand.sim.fidelity --out docs/fidelity-mujoco.md
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from .evaluate import HOLD_EPS, HOLD_MIN, TOLERANCE
from .objects import OBJECTS
from .pipeline import teleoperate

AXES = ("x", "y", "z")


def fit_gain_lag(t_u: np.ndarray, u: np.ndarray, t_o: np.ndarray, o: np.ndarray) -> tuple[float, float]:
    """`o(t) = k u(t - L) + c` by least squares for L in -100..500 ms (1 ms);
    the (k, L in ms) of the smallest mean squared residual."""
    best = (np.inf, np.nan, np.nan)
    for lag_ms in range(-100, 501):
        at = t_o - lag_ms * 1e-3
        keep = (at >= t_u[0]) & (at <= t_u[-1])
        if keep.sum() < 10:
            continue
        x = np.interp(at[keep], t_u, u)
        y = o[keep]
        vx = np.var(x)
        if vx <= 1e-12:
            continue
        k = np.mean((x - x.mean()) * (y - y.mean())) / vx
        c = y.mean() - k * x.mean()
        mse = np.mean((y - k * x - c) ** 2)
        if mse < best[0]:
            best = (mse, k, float(lag_ms))
    return best[1], best[2]


def holds(t: np.ndarray, u: np.ndarray) -> list[tuple[float, float]]:
    """Intervals where the operator's angle stays within HOLD_EPS for at
    least HOLD_MIN s."""
    out, start = [], 0
    for i in range(1, len(t) + 1):
        if i == len(t) or abs(u[i] - u[start]) > HOLD_EPS:
            if t[i - 1] - t[start] >= HOLD_MIN:
                out.append((t[start], t[i - 1]))
            start = i
    return out


def score(obj: str, axis: str, duration: float, predictor: str, link: str, profile: str, seed: int) -> dict:
    r = teleoperate(obj, axis, duration=duration, predictor=predictor, link=link, profile=profile, seed=seed)
    a = AXES.index(axis)
    u, o = r.truth[:, a], r.achieved[:, a]
    k, lag = fit_gain_lag(r.t, u, r.t, o)
    rng = float(u.max() - u.min())
    off = [b for b in range(3) if b != a]
    hs = holds(r.t, u)
    reached = sum(1 for (_, t1) in hs if abs(np.interp(t1, r.t, o) - np.interp(t1, r.t, u)) <= TOLERANCE)
    return {
        "object": obj,
        "axis": axis,
        "gain": k,
        "lag_ms": lag,
        "rms_share": float(np.sqrt(np.mean((o - u) ** 2)) / rng),
        "leak_share": float(np.sqrt(np.mean(np.sum(r.achieved[:, off] ** 2, axis=1))) / rng),
        "dropped": bool(r.summary["dropped"]),
        "holds": len(hs),
        "holds_reached": reached,
    }


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="docs/fidelity-mujoco.md")
    ap.add_argument("--duration", type=float, default=8.0)
    ap.add_argument("--predictor", default="attention-cnn")
    ap.add_argument("--link", default="5g")
    ap.add_argument("--profile", default="steady")
    ap.add_argument("--objects", default="all", help="comma-separated keys or 'all'")
    args = ap.parse_args(argv)
    keys = [o.key for o in OBJECTS]
    objs = keys if args.objects == "all" else args.objects.split(",")
    unknown = [k for k in objs if k not in keys]
    if unknown:
        ap.error(f"--objects: unknown {', '.join(unknown)} (the objects are {', '.join(keys)})")
    started = time.time()
    rows = []
    for key in objs:
        for j, axis in enumerate(AXES):
            # The seed from the object's place in the catalogue, so a subset
            # reproduces the full table's rows.
            seed = 31 * keys.index(key) + j
            rows.append(score(key, axis, args.duration, args.predictor, args.link, args.profile, seed=seed))
            print(rows[-1], flush=True)
    took = time.time() - started
    full = [r for r in rows if not r["dropped"] and r["holds"] > 0 and r["holds_reached"] == r["holds"]]
    lines = [
        "# The operator's view on MuJoCo (generated)",
        "",
        f"Command: `python -m telehand.sim.fidelity --out {args.out}` ({took:.0f} s). Operator `{args.profile}`, "
        f"{args.duration:.0f} s per run, link `{args.link}`, predictor `{args.predictor}`, the glove estimator with "
        "`calibration/synthetic-steady.toml`, through teleopd's own master, link and slave (`telehand.Lockstep`) as "
        "config/teleopd-mujoco.toml sets them (100 Hz resolved rate, goal rate fed forward, eta 4, at most 2 rad/s, rolling contacts, slip compensation over 1 s, "
        "the MuJoCo gains, the grasp planned 3 mm inside), MuJoCo as the slave's external plant. Gain, lag, RMS and leak as in docs/fidelity.md (against the "
        "operator's true rotation); a hold is reached when the object is within "
        f"{TOLERANCE} rad of the operator's angle at its end.",
        "",
        (
            "The object is the daemon's: the paper object's shape and size, 50 g of plastic (the MuJoCo plant's, "
            "`telehand.sim.hand`), in the grasp the slave plans (`slave.grasp = \"by-shape\"`, `GraspSpec::for_shape`: index and middle "
            "spread wide across the palm, 0.8 of the object's half-width each way, for the lever a turn about z "
            "needs against the contacts' torsional friction; spheres and cylinders touched from +x with the object "
            "10 mm nearer the palm, a cylinder as long as wide lying along the fingers 18 mm nearer). With the default tripod for every shape, "
            "every cylinder and sphere left the grasp (8 of 36 runs held and reached every hold, 24 dropped); with "
            "the narrower by-shape grasp of before (index and middle 0.45 of the half-width to either side, cylinders across the fingers) 15 "
            "of 36 did, 10 dropped, and cubes about z lagged 235-490 ms. With the wide grasp but the speed capped at 1 rad/s, no slip compensation and every round object 10 mm nearer the palm, 34 did, the 60 mm cylinder dropped about y, and the lag median was 48 ms (cubes about z 96-195 ms, every object about y 44-81 ms)."
        ),
        "",
        f"Runs with no drop and every hold reached: **{len(full)} of {len(rows)}**; dropped: "
        f"**{sum(r['dropped'] for r in rows)}**; gain median {np.median([r['gain'] for r in rows]):.2f}; "
        f"lag median {np.median([r['lag_ms'] for r in rows]):.0f} ms.",
        "",
        "| object | axis | gain | lag ms | RMS | leak | dropped | holds reached |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['object']} | {r['axis']} | {r['gain']:.2f} | {r['lag_ms']:.0f} | {100 * r['rms_share']:.1f} % | "
            f"{100 * r['leak_share']:.1f} % | {'yes' if r['dropped'] else 'no'} | {r['holds_reached']} / {r['holds']} |"
        )
    with open(args.out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
