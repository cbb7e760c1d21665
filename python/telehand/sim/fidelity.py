"""The operator's view on MuJoCo: the twelve objects O1-O12 about x, y and z
through the whole pipeline (`telehand.sim.pipeline.teleoperate`: operator ->
teleopd's master (glove estimator with the shipped calibration, predictor)
-> its link -> its slave (the Rust controller) -> MuJoCo), scored against the operator's true rotation
with the fit of `teleopd eval` (docs/fidelity.md).

    python -m telehand.sim.fidelity --out docs/fidelity-mujoco.md --others all

The table is the first operator's (`--profile`); `--others` adds a summary
line for each other operator profile (`all`: every one teleopd knows).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import telehand as th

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


def score(obj: str, axis: str, duration: float, predictor: str, link: str, profile: str, seed: int,
          motion: str = "move-and-wait") -> dict:
    r = teleoperate(obj, axis, duration=duration, predictor=predictor, link=link, profile=profile, seed=seed,
                    motion=motion)
    a = AXES.index(axis)
    u, o = r.truth[:, a], r.achieved[:, a]
    k, lag = fit_gain_lag(r.t, u, r.t, o)
    # The robot's own lag: the object behind the goal the slave applied.
    _, robot_lag = fit_gain_lag(r.t, r.applied[:, a], r.t, o)
    rng = float(u.max() - u.min())
    off = [b for b in range(3) if b != a]
    hs = holds(r.t, u)

    def reaches(x: np.ndarray) -> list[bool]:
        """Whether the series `x` is within TOLERANCE of the operator at each hold's end."""
        return [abs(np.interp(t1, r.t, x) - np.interp(t1, r.t, u)) <= TOLERANCE for (_, t1) in hs]

    reached = sum(reaches(o))
    # Holds the operator's estimated intent itself misses (the glove
    # estimator's error): no robot that follows its goal reaches them.
    estimate_missed = sum(not ok for ok in reaches(r.estimated[:, a]))
    return {
        "object": obj,
        "axis": axis,
        "gain": k,
        "lag_ms": lag,
        "robot_lag_ms": robot_lag,
        "rms_share": float(np.sqrt(np.mean((o - u) ** 2)) / rng),
        "leak_share": float(np.sqrt(np.mean(np.sum(r.achieved[:, off] ** 2, axis=1))) / rng),
        "dropped": bool(r.summary["dropped"]),
        "holds": len(hs),
        "holds_reached": reached,
        "holds_estimate_missed": estimate_missed,
    }


#: The issue's lag criterion (docs/fidelity.md): lag within this many ms
#: and RMS at zero lag within LAG_OK_RMS of the motion's range.
LAG_OK_MS, LAG_OK_RMS = 15.0, 0.10


def summarise(rows: list[dict]) -> dict:
    """Counts over one operator's runs: every hold reached with no drop
    (`full`), those also within 15 ms and 10 % (`lag_ok`), drops, and the
    medians of gain and lag; of the runs not dropped and not full, those
    with no hold to reach (`no_hold`: the operator's angle never stayed
    still long enough) and those that missed a hold the estimated intent
    itself missed (`estimate_missed`)."""
    full = [r for r in rows if not r["dropped"] and r["holds"] > 0 and r["holds_reached"] == r["holds"]]
    short = [r for r in rows if not r["dropped"] and r["holds_reached"] < r["holds"]]
    return {
        "runs": len(rows),
        "full": len(full),
        "no_hold": sum(1 for r in rows if not r["dropped"] and r["holds"] == 0),
        "estimate_missed": sum(1 for r in short if r["holds_estimate_missed"] > 0),
        "lag_ok": sum(1 for r in full if abs(r["lag_ms"]) <= LAG_OK_MS and r["rms_share"] <= LAG_OK_RMS),
        "dropped": sum(r["dropped"] for r in rows),
        "gain_median": float(np.median([r["gain"] for r in rows])),
        "lag_median": float(np.median([r["lag_ms"] for r in rows])),
        "robot_lag_max": max((r["robot_lag_ms"] for r in rows if not r["dropped"]), default=float("nan")),
    }


def run_seed(keys: list[str], key: str, axis: str) -> int:
    """The seed of the run of object `key` about `axis`: from the object's
    place in the catalogue `keys`, so a subset reproduces the full table's
    rows."""
    return 31 * keys.index(key) + AXES.index(axis)


def run_profile(objs: list[str], keys: list[str], args: argparse.Namespace, profile: str) -> list[dict]:
    """Every object of `objs` about x, y and z for one operator profile."""
    rows = []
    for key in objs:
        for axis in AXES:
            seed = run_seed(keys, key, axis)
            rows.append(score(key, axis, args.duration, args.predictor, args.link, profile, seed=seed,
                              motion=args.motion))
            print(profile, rows[-1], flush=True)
    return rows


def _settings(predictor: str) -> str:
    """The page's description of the settings the runs use, read from
    their configuration as the daemon resolves it (`th.daemon_config`):
    the trim (none for hold, which has no trajectory to trim), then the
    resolved rate's gain, speed cap and slip compensation, and the grasp's
    inset."""
    from .pipeline import MUJOCO_CONFIG

    slave = th.daemon_config([(str(MUJOCO_CONFIG), MUJOCO_CONFIG.read_text())])["slave"]
    rr = slave["controller"]["resolved_rate"]
    gain, bound = slave["lag_trim_gain"], slave["lag_trim_max_ms"]
    trim = "" if predictor == "hold" or gain <= 0.0 else (
        f"the object's measured lag behind the operator's intent trimmed (gain {gain:g}, by at most {bound:g} ms), ")
    slip, head, ball = rr["slip_compensation_s"], rr["slip_speed_headroom"], rr["sphere_slip_speed_headroom"]
    headroom = "" if slip <= 0 or max(head, ball) <= 1 else (
        f" (the fingers at most {head:g} times as fast as the cap" + (f", {ball:g} on a sphere)" if ball != head else ")"))
    ball_cap = rr["sphere_max_angular_speed"]
    cap = f"at most {rr['max_angular_speed']:g} rad/s" + (f" ({ball_cap:g} on a sphere)" if ball_cap > 0 else "")
    return (f"{trim}eta {rr['eta']:g}, {cap}, "
            f"{'rolling contacts' if rr['rolling_contacts'] else 'the tip centres moved with the object'}, "
            f"{f'slip compensation over {slip:g} s' if slip > 0 else 'no slip compensation'}{headroom}, "
            f"the MuJoCo gains, the grasp planned {1000 * slave['grasp_inset_m']:g} mm inside")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=None,
                    help="the page (default docs/fidelity-mujoco.md; with --motion, docs/fidelity-mujoco-<motion>.md)")
    ap.add_argument("--duration", type=float, default=8.0)
    ap.add_argument("--predictor", default="attention-cnn")
    ap.add_argument("--link", default="5g")
    ap.add_argument("--profile", default="steady")
    ap.add_argument("--motion", default="move-and-wait",
                    help="the operators' motion (master.motion: move-and-wait, sines or via-points, never trained on)")
    ap.add_argument("--objects", default="all", help="comma-separated keys or 'all'")
    ap.add_argument("--others", default="", help="other operator profiles for the summary (comma-separated, 'all')")
    args = ap.parse_args(argv)
    def daemon_accepts(flag: str, key: str, value: str) -> None:
        # The daemon's own check of master.<key> (the motion families; named
        # or personalised operators such as fast#77), not a copy of its list.
        try:
            th.daemon_config([(flag, f"[master]\n{key} = {json.dumps(value)}")])
        except th.StageError as e:
            ap.error(str(e))

    daemon_accepts("--motion", "motion", args.motion)
    if args.out is None:
        args.out = "docs/fidelity-mujoco.md" if args.motion == "move-and-wait" else f"docs/fidelity-mujoco-{args.motion}.md"
    known = th.operator_profiles()
    others = [p for p in known if p != args.profile] if args.others == "all" else [
        p for p in args.others.split(",") if p]
    for p in [args.profile, *others]:
        daemon_accepts("--profile" if p == args.profile else "--others", "operator", p)
    keys = [o.key for o in OBJECTS]
    objs = keys if args.objects == "all" else args.objects.split(",")
    unknown = [k for k in objs if k not in keys]
    if unknown:
        ap.error(f"--objects: unknown {', '.join(unknown)} (the objects are {', '.join(keys)})")
    started = time.time()
    rows = run_profile(objs, keys, args, args.profile)
    summaries = [(p, summarise(run_profile(objs, keys, args, p))) for p in others]
    took = time.time() - started
    mine = summarise(rows)
    # The command line as given: --out, the profile, link, predictor and motion where
    # not the defaults, --others.
    flags = "".join(f" --{k} {getattr(args, k)}" for k in ("profile", "link", "predictor", "motion")
                    if getattr(args, k) != ap.get_default(k))
    settings = _settings(args.predictor)
    flags += f" --others {args.others}" if others else ""
    lines = [
        "# The operator's view on MuJoCo (generated)",
        "",
        f"Command: `python -m telehand.sim.fidelity --out {args.out}{flags}` ({took:.0f} s). Operator `{args.profile}`"
        f"{'' if args.motion == 'move-and-wait' else f' moving by {args.motion}'}, "
        f"{args.duration:.0f} s per run, link `{args.link}`, predictor `{args.predictor}`, the glove estimator with "
        "`calibration/synthetic-steady.toml`, through teleopd's own master, link and slave (`telehand.Lockstep`) as "
        f"config/teleopd-mujoco.toml sets them (100 Hz resolved rate, the trajectory's rate at the present fed forward, {settings}, "
        "the goal held within the by-shape grasps' reach of 0.4 rad about y), MuJoCo as the slave's external plant. Gain, lag, RMS and leak as in docs/fidelity.md (against the "
        "operator's true rotation); a hold is reached when the object is within "
        f"{TOLERANCE} rad of the operator's angle at its end.",
        "",
        (
            "The object is the daemon's: the paper object's shape and size, 50 g of plastic (the MuJoCo plant's, "
            "`telehand.sim.hand`), in the grasp the slave plans (`slave.grasp = \"by-shape\"`, `GraspSpec::for_shape`: index and middle "
            "spread wide across the palm, 0.8 of the object's half-width each way, for the lever a turn about z "
            "needs against the contacts' torsional friction; spheres and cylinders touched from +x with the object "
            "10 mm nearer the palm, a cylinder as long as wide lying along the fingers 26 mm nearer). With the default tripod for every shape, "
            "every cylinder and sphere left the grasp (8 of 36 runs held and reached every hold, 24 dropped); with "
            "the narrower by-shape grasp of before (index and middle 0.45 of the half-width to either side, cylinders across the fingers) 15 "
            "of 36 did, 10 dropped, and cubes about z lagged 235-490 ms. With the wide grasp but the speed capped at 1 rad/s, no slip compensation and every round object 10 mm nearer the palm, 34 did, the 60 mm cylinder dropped about y, and the lag median was 48 ms (cubes about z 96-195 ms, every object about y 44-81 ms)."
        ),
        "",
        f"Runs with no drop and every hold reached: **{mine['full']} of {mine['runs']}**, of them within "
        f"{LAG_OK_MS:.0f} ms and {100 * LAG_OK_RMS:.0f} % (issue 15's lag figure): **{mine['lag_ok']}**; dropped: "
        f"**{mine['dropped']}**; gain median {mine['gain_median']:.2f}; lag median {mine['lag_median']:.0f} ms. The robot's "
        "own lag is the object's behind the goal the slave applied (the same fit), the figure the issue bounds by 30 ms on "
        f"the ideal link without prediction (`--link ideal --predictor hold`); at most {mine['robot_lag_max']:.0f} ms here "
        "(runs that kept the object).",
        "",
        "| object | axis | gain | lag ms | robot's lag ms | RMS | leak | dropped | holds reached |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['object']} | {r['axis']} | {r['gain']:.2f} | {r['lag_ms']:.0f} | {r['robot_lag_ms']:.0f} | "
            f"{100 * r['rms_share']:.1f} % | "
            f"{100 * r['leak_share']:.1f} % | {'yes' if r['dropped'] else 'no'} | {r['holds_reached']} / {r['holds']} |"
        )
    if summaries:
        lines += [
            "",
            "## Every operator",
            "",
            f"The same {len(rows)} runs for the table's operator and each other profile (`--others`), summarised: every hold reached "
            f"with no drop; of those, within {LAG_OK_MS:.0f} ms and {100 * LAG_OK_RMS:.0f} %; dropped; medians. Of the "
            "other runs that kept the object: those with no hold to reach (the operator's angle never stayed within "
            f"{HOLD_EPS} rad for {HOLD_MIN} s), and those that missed a hold the operator's estimated intent itself "
            "missed (the glove estimator's error, which no robot that follows its goal cancels).",
            "",
            "| operator | every hold, no drop | within 15 ms and 10 % | dropped | no hold | missed with the estimate "
            "| gain median | lag median ms |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for p, m in [(args.profile, mine)] + summaries:
            lines.append(f"| {p} | {m['full']} / {m['runs']} | {m['lag_ok']} | {m['dropped']} | {m['no_hold']} | "
                         f"{m['estimate_missed']} | {m['gain_median']:.2f} | {m['lag_median']:.0f} |")
    with open(args.out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
