"""The twelve-object table: each object O1-O12 rotated about x, y and z
toward the synthetic operator's goal, in MuJoCo, with the Rust controller.

    python -m telehand.sim.evaluate --out docs/sim-objects.md

Writes the Markdown table (achieved rotation, error, drops per object and
axis), a figure of object angle vs time (docs/sim-objects.svg), and, where
MuJoCo can render offscreen (MUJOCO_GL=egl), a PNG snapshot per axis of one
object.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import telehand as th

from .loop import DROP_DISTANCE, Simulation
from .objects import OBJECTS, SimObject

AXES = ("x", "y", "z")

#: The simulation's controller settings: joint stiffness and damping four
#: times the crate defaults (the defaults are tuned for the Rust plant's
#: sticking contacts; MuJoCo's soft, slipping contacts need a stiffer
#: hand), a minimum normal force of 1.5 N.
SIM_CONTROLLER = {
    "impedance": {"stiffness": [6.0, 6.0, 4.0, 2.4], "damping": [0.008, 0.008, 0.004, 0.0008]},
    "grasp_force": {"min_normal_force": 1.5},
}
#: The grasp is planned 3 mm inside the object's surface (a squeeze preload).
INSET = 0.003
#: Stiffer contacts than MuJoCo's default (time constant 2 ms).
SOLREF = (0.002, 1.0)
#: A run reaches the goal when, not dropped, the object is within this
#: angle of the goal at the end of every hold of the operator's goal.
TOLERANCE = 0.05
#: A hold: the operator's goal stays within HOLD_EPS rad for at least HOLD_MIN s.
HOLD_MIN = 0.3
HOLD_EPS = 0.01

def grasp_spec(obj: SimObject, inset: float = INSET) -> dict:
    """The simulation's grasp of `obj` (a ``Grasp.build`` spec): the grasp
    the daemon's ``slave.grasp = "by-shape"`` plans (``Grasp.for_shape_spec``:
    a wide tripod on a cube; on a sphere or cylinder the round-object
    tripod, touching from +x, the object 10 mm nearer the palm, a cylinder
    along the fingers)."""
    model = obj.object_model(inset)
    return th.Grasp.for_shape_spec(model)


def operator_goal(obj: SimObject, axis: str, duration: float, seed: int = 0, profile: str = "steady"):
    """The synthetic operator's goal θ(t) (hand frame) for rotating `obj`
    about `axis`: its true object rotation (move-and-wait, the paper's
    human profile), mirrored from the left glove into the right hand."""
    shape = obj.shape
    size = obj.size if shape == "cube" else 2 * obj.size
    op = th.Operator(profile=profile, shape=shape, size=size, axis=axis, duration=duration, rate=100.0, seed=seed)
    s = op.samples()
    t = s["stamp_ns"].astype(np.float64) * 1e-9
    theta = th.mirror_rotation(s["truth_rotation"])

    def goal(now: float) -> np.ndarray:
        k = int(np.searchsorted(t, now, side="right")) - 1
        return theta[max(k, 0)]

    return goal


def holds(t: np.ndarray, goal: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) sample indices of the holds of a goal trace (rows of
    θ): maximal runs over which θ stays within HOLD_EPS of its first value
    for at least HOLD_MIN s."""
    out = []
    start = 0
    for i in range(1, len(t) + 1):
        if i == len(t) or np.abs(goal[i] - goal[start]).max() > HOLD_EPS:
            if t[i - 1] - t[start] >= HOLD_MIN:
                out.append((start, i - 1))
            start = i
    return out


@dataclass
class Result:
    obj: SimObject
    axis: str
    goal: float  # the last hold's goal about the task axis (rad)
    achieved: float  # the object's rotation about it at that hold's end (rad)
    error: float  # |log(R_goalᵀ R)| there (rad)
    worst: float  # the largest such error over the holds away from zero (rad)
    settle: float  # the longest time from a hold's start until the error stays below TOLERANCE (s; inf if never)
    holds: int  # holds away from zero
    rms: float
    dropped: bool
    dropped_at: float | None
    trace: dict

    @property
    def reached(self) -> bool:
        return not self.dropped and self.holds > 0 and self.worst < TOLERANCE


def run_case(obj: SimObject, axis: str, duration: float, seed: int = 0) -> Result:
    sim = Simulation(obj, SIM_CONTROLLER, solref=SOLREF, grasp_spec=grasp_spec(obj))
    goal = operator_goal(obj, axis, duration, seed)
    tr = sim.run(goal, duration).arrays()
    k = AXES.index(axis)
    t, err = tr["t"], tr["error"]
    moved = [(a, b) for a, b in holds(t, tr["goal"]) if abs(tr["goal"][a][k]) > 0.02]
    last = moved[-1][1] if moved else len(t) - 1
    settle = 0.0
    for a, b in moved:
        above = np.nonzero(err[a : b + 1] >= TOLERANCE)[0]
        if len(above) == 0:
            continue
        settle = max(settle, float("inf") if above[-1] == b - a else float(t[a + above[-1] + 1] - t[a]))
    return Result(
        obj=obj,
        axis=axis,
        goal=float(tr["goal"][last][k]),
        achieved=float(tr["achieved"][last][k]),
        error=float(err[last]),
        worst=max((float(err[b]) for _, b in moved), default=float("nan")),
        settle=settle,
        holds=len(moved),
        rms=float(np.sqrt(np.mean(np.square(err)))),
        dropped=sim.dropped_at is not None,
        dropped_at=sim.dropped_at,
        trace=tr,
    )


def table(results: list[Result], duration: float, wall: float) -> str:
    reached = sum(r.reached for r in results)
    drops = sum(r.dropped for r in results)
    settled = [r.settle for r in results if r.reached]
    lines = [
        "# The twelve objects in MuJoCo",
        "",
        "Generated by `python -m telehand.sim.evaluate --out docs/sim-objects.md` "
        f"({wall:.0f} s on this machine).",
        "",
        "The Allegro hand (urdf/allegro_hand_right.urdf, fixed base, gravity along the fingers) holds each object in a "
        "tripod grasp (thumb, index, middle; the daemon's `slave.grasp = \"by-shape\"`, `GraspSpec::for_shape`: "
        "index and middle spread wide across the palm, and for spheres and cylinders touching from +x with the "
        "object 10 mm nearer the palm, a cylinder lying along the fingers) and rotates it about the palm-frame x, y and z axes toward the "
        "synthetic operator's goal (profile `steady`, its true object rotation, move-and-wait with the paper's human "
        f"profile) for {duration:.0f} s. The Rust controller (resolved rate 20 Hz, impedance 333 Hz, grasp forces) runs "
        "through the bindings at 1 kHz on MuJoCo's joint state and the simulated object pose (the paper's camera T); "
        "MuJoCo steps at 0.5 ms with elliptic friction cones. Objects, sizes, masses and friction: "
        "`python/telehand/sim/objects.py` and the object list below.",
        "",
        f"- **holds**: stretches of at least {HOLD_MIN} s over which the operator's goal stays still (within "
        f"{HOLD_EPS * 1e3:.0f} mrad), away from zero; the operator moves, then waits, as in the paper.",
        "- **goal / achieved**: the rotation about the task axis at the end of the last hold (rad; achieved = "
        "log(R R_ref^T) of the simulated object).",
        "- **error**: angle of log(R_goalᵀ R) there (rad); **worst**: the largest such error at the end of any hold; "
        f"**settle**: the longest time from a hold's start until the error stays below {TOLERANCE} rad (the goal "
        "moves during the first 0.2-0.6 s of it as the operator's move ends); **rms**: over the whole run, moves "
        "included.",
        f"- **drop**: the object's centre left the grasp (> {DROP_DISTANCE * 1e3:.0f} mm from its grasp position); "
        "the time is when.",
        f"- **reached**: not dropped and the error below {TOLERANCE} rad at the end of every hold.",
        "",
        f"**{reached} of {len(results)} object × axis runs reached the goal; {drops} dropped.**"
        + (f" Settling time of those: median {np.median(settled):.2f} s, max {max(settled):.2f} s." if settled else ""),
        "",
        "| object | mass g | μ | axis | holds | goal rad | achieved rad | error rad | worst rad | settle s | rms rad | drop | reached |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        drop = f"yes ({r.dropped_at:.2f} s)" if r.dropped else "no"
        gone = r.dropped or r.holds == 0
        ach = "—" if gone else f"{r.achieved:+.3f}"
        err = "—" if gone else f"{r.error:.3f}"
        worst = "—" if gone else f"{r.worst:.3f}"
        settle = "—" if gone else ("never" if np.isinf(r.settle) else f"{r.settle:.2f}")
        rms = "—" if r.dropped else f"{r.rms:.3f}"
        lines.append(
            f"| {r.obj.key} {r.obj.describe()} | {r.obj.mass * 1e3:.1f} | {r.obj.friction} | {r.axis} | {r.holds} | "
            f"{r.goal:+.3f} | {ach} | {err} | {worst} | {settle} | {rms} | {drop} | {'yes' if r.reached else 'no'} |"
        )
    lines += ["", "![object angle vs time](sim-objects.svg)", ""]
    return "\n".join(lines)


def figure(results: list[Result], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(1, 3, figsize=(15, 4.2), sharey=True)
    for j, axis in enumerate(AXES):
        ax = axs[j]
        first = True
        for r in results:
            if r.axis != axis:
                continue
            t = r.trace["t"]
            k = AXES.index(axis)
            if first:
                ax.plot(t, r.trace["goal"][:, k], "k--", lw=2, label="operator goal")
                first = False
            a = r.trace["achieved"][:, k].copy()
            if r.dropped:
                a[t > (r.dropped_at or 0)] = np.nan
            ax.plot(t, a, lw=1, label=r.obj.key + (" (dropped)" if r.dropped else ""))
        ax.set_title(f"rotation about {axis}")
        ax.set_xlabel("t (s)")
        ax.set_ylim(-0.6, 0.6)
        ax.grid(alpha=0.3)
    axs[0].set_ylabel("object angle (rad)")
    axs[2].legend(fontsize=7, ncol=2, loc="lower right")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="docs/sim-objects.md")
    ap.add_argument("--duration", type=float, default=4.0)
    ap.add_argument("--objects", default="all", help="comma-separated keys (O1,O7) or 'all'")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-render", action="store_true")
    args = ap.parse_args(argv)
    objs = OBJECTS if args.objects == "all" else [o for o in OBJECTS if o.key in args.objects.split(",")]
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    results = []
    for o in objs:
        for axis in AXES:
            r = run_case(o, axis, args.duration, args.seed)
            results.append(r)
            print(f"{o.key:4s} {axis}: goal {r.goal:+.3f} achieved {r.achieved:+.3f} err {r.error:.3f} "
                  f"worst {r.worst:.3f} {'DROPPED' if r.dropped else ''}", file=sys.stderr)
    wall = time.perf_counter() - t0
    fig = out.with_suffix(".svg")
    figure(results, fig)
    text = table(results, args.duration, wall)
    if not args.no_render:
        from .render import renderer_available, snapshot

        if renderer_available():
            snaps = []
            for axis in AXES:
                sim = Simulation(objs[0], SIM_CONTROLLER, solref=SOLREF, grasp_spec=grasp_spec(objs[0]))
                sim.run(operator_goal(objs[0], axis, args.duration, args.seed), args.duration / 2)
                p = out.with_name(f"{out.stem}-{objs[0].key}-{axis}.png")
                snapshot(sim, p)
                snaps.append(p.name)
            text += f"\nSnapshots of {objs[0].key} mid-run (MuJoCo offscreen, MUJOCO_GL={os.environ.get('MUJOCO_GL', 'default')}): "
            text += ", ".join(f"![{s}]({s})" for s in snaps) + "\n"
        else:
            text += "\nNo offscreen renderer here (EGL/OSMesa): the figure above is the matplotlib plot.\n"
    out.write_text(text)
    print(f"wrote {out} and {fig}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
