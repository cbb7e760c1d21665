#!/usr/bin/env python3
"""Generate the golden kinematics/dynamics fixtures for crates/kinematics.

For every URDF in MODELS, build a fixed-base Pinocchio model (default gravity
(0, 0, -9.81)), draw N_SAMPLES random states from a seeded numpy Generator
(q uniform within the joint limits; v, a, tau_in standard normal) and record
frame placements, fingertip Jacobians (WORLD, LOCAL_WORLD_ALIGNED, LOCAL),
RNEA, CRBA (full symmetric), generalized gravity, nonlinear effects, the
Coriolis matrix and ABA, as JSON with full float precision.

    .venv/bin/python scripts/gen_kinematics_fixtures.py          # write
    .venv/bin/python scripts/gen_kinematics_fixtures.py --check  # compare

--check regenerates in memory and compares against the committed files
(structure exactly, numbers to TOL relative-or-absolute); it exits 1 on any
difference. python/tests/test_kinematics_fixtures.py imports this module.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

REPO = Path(__file__).resolve().parent.parent
FIXTURE_DIR = REPO / "crates" / "kinematics" / "tests" / "fixtures"
SEED = 12345
N_SAMPLES = 20
GRAVITY = [0.0, 0.0, -9.81]
TOL = 1e-12

# name -> (URDF path relative to the repository root, expected joint count)
MODELS = {
    "allegro_hand_right": ("urdf/allegro_hand_right.urdf", 16),
    "dexmo_glove_left": ("urdf/dexmo_glove_left.urdf", 11),
}


def load_model(urdf_rel: str) -> pin.Model:
    """Fixed-base model; Pinocchio's default gravity is (0, 0, -9.81)."""
    model = pin.buildModelFromUrdf(str(REPO / urdf_rel))
    assert np.allclose(model.gravity.linear, GRAVITY), model.gravity.linear
    return model


def _mat(m) -> list[list[float]]:
    return [[float(x) for x in row] for row in np.asarray(m)]


def _vec(v) -> list[float]:
    return [float(x) for x in np.asarray(v).ravel()]


def generate(name: str) -> dict:
    """Build the fixture dictionary for one model (deterministic)."""
    urdf_rel, n_joints = MODELS[name]
    model = load_model(urdf_rel)
    data = model.createData()

    joint_names = list(model.names)[1:]
    if len(joint_names) != n_joints or model.nq != n_joints or model.nv != n_joints:
        raise SystemExit(
            f"{urdf_rel}: expected {n_joints} one-dof joints, got "
            f"{len(joint_names)} joints, nq={model.nq}, nv={model.nv}"
        )
    for j in model.joints[1:]:
        assert j.nq == 1 and j.nv == 1, j

    frame_names = [
        f.name for f in model.frames
        if f.type == pin.FrameType.BODY and f.name != "universe"
    ]
    tip_names = [n for n in frame_names if n.endswith("_tip")]
    frame_ids = {n: model.getFrameId(n, pin.FrameType.BODY) for n in frame_names}

    lower = np.asarray(model.lowerPositionLimit)
    upper = np.asarray(model.upperPositionLimit)
    rng = np.random.default_rng(SEED)
    nv = model.nv

    samples = []
    for _ in range(N_SAMPLES):
        q = rng.uniform(lower, upper)
        v = rng.standard_normal(nv)
        a = rng.standard_normal(nv)
        tau_in = rng.standard_normal(nv)

        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        frames = {}
        for n in frame_names:
            M = data.oMf[frame_ids[n]]
            frames[n] = {"translation": _vec(M.translation), "rotation": _mat(M.rotation)}

        jac = {}
        for key, ref in (
            ("jacobians_world", pin.ReferenceFrame.WORLD),
            ("jacobians_local_world_aligned", pin.ReferenceFrame.LOCAL_WORLD_ALIGNED),
            ("jacobians_local", pin.ReferenceFrame.LOCAL),
        ):
            jac[key] = {
                n: _mat(pin.computeFrameJacobian(model, data, q, frame_ids[n], ref))
                for n in tip_names
            }

        rnea = np.array(pin.rnea(model, data, q, v, a))
        M = np.array(pin.crba(model, data, q))
        M = np.triu(M) + np.triu(M, 1).T
        g = np.array(pin.computeGeneralizedGravity(model, data, q))
        nle = np.array(pin.nonLinearEffects(model, data, q, v))
        C = np.array(pin.computeCoriolisMatrix(model, data, q, v))
        ddq = np.array(pin.aba(model, data, q, v, tau_in))

        samples.append({
            "q": _vec(q), "v": _vec(v), "a": _vec(a), "tau_in": _vec(tau_in),
            "frames": frames,
            **jac,
            "rnea": _vec(rnea),
            "crba": _mat(M),
            "gravity": _vec(g),
            "nle": _vec(nle),
            "coriolis_matrix": _mat(C),
            "aba": _vec(ddq),
        })

    return {
        "urdf": urdf_rel,
        "pinocchio_version": pin.__version__,
        "seed": SEED,
        "gravity": list(GRAVITY),
        "joint_names": joint_names,
        "frame_names": frame_names,
        "jacobian_frames": tip_names,
        "total_mass": float(pin.computeTotalMass(model)),
        "joint_limits": {
            "lower": _vec(lower),
            "upper": _vec(upper),
            "effort": _vec(model.effortLimit),
            "velocity": _vec(model.velocityLimit),
        },
        "samples": samples,
    }


def fixture_path(name: str) -> Path:
    return FIXTURE_DIR / f"{name}.json"


def compare(new, old, tol: float = TOL, path: str = "$") -> list[str]:
    """Differences between two fixture trees: structure and strings exactly,
    numbers to |a - b| <= tol * max(1, |b|). 'pinocchio_version' is ignored."""
    out: list[str] = []
    if isinstance(old, dict):
        if not isinstance(new, dict) or list(new.keys()) != list(old.keys()):
            return [f"{path}: keys differ"]
        for k in old:
            if k == "pinocchio_version":
                continue
            out += compare(new[k], old[k], tol, f"{path}.{k}")
    elif isinstance(old, list):
        if not isinstance(new, list) or len(new) != len(old):
            return [f"{path}: length differs"]
        for i, (x, y) in enumerate(zip(new, old)):
            out += compare(x, y, tol, f"{path}[{i}]")
            if len(out) > 20:
                break
    elif isinstance(old, bool) or isinstance(old, str) or old is None:
        if new != old:
            out.append(f"{path}: {new!r} != {old!r}")
    elif isinstance(old, (int, float)):
        if not isinstance(new, (int, float)) or isinstance(new, bool):
            return [f"{path}: type differs"]
        if not (math.isfinite(new) and math.isfinite(old)):
            if not (new == old or (math.isnan(new) and math.isnan(old))):
                out.append(f"{path}: {new} != {old}")
        elif abs(new - old) > tol * max(1.0, abs(old)):
            out.append(f"{path}: {new!r} != {old!r}")
    else:
        out.append(f"{path}: unexpected type {type(old)}")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true",
                    help="compare against the committed fixtures instead of writing")
    args = ap.parse_args(argv)
    FIXTURE_DIR.mkdir(parents=True, exist_ok=True)
    bad = 0
    for name in MODELS:
        fx = generate(name)
        p = fixture_path(name)
        model = load_model(MODELS[name][0])
        all_links = sum(inertia.mass for inertia in model.inertias)
        print(f"{name}: {len(fx['joint_names'])} joints; total mass: "
              f"pin.computeTotalMass {fx['total_mass']:.6f} kg (moving bodies only), "
              f"all links {all_links:.6f} kg (base_link {model.inertias[0].mass:.6f} kg "
              f"sits on the universe joint)")
        if args.check:
            if not p.exists():
                print(f"  MISSING {p.relative_to(REPO)}")
                bad += 1
                continue
            diffs = compare(fx, json.loads(p.read_text()))
            if diffs:
                bad += 1
                print(f"  STALE {p.relative_to(REPO)}:")
                for d in diffs[:20]:
                    print(f"    {d}")
            else:
                print(f"  ok {p.relative_to(REPO)}")
        else:
            with open(p, "w") as fh:
                json.dump(fx, fh)
                fh.write("\n")
            print(f"  wrote {p.relative_to(REPO)} ({p.stat().st_size} bytes)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
