#!/usr/bin/env python3
"""Generate the paper estimator's reference fixture for crates/intent.

An independent computation of the paper's Algorithm 2 (steps 2-3) with
Pinocchio and numpy, from the URDFs and the binding TOML alone (no
telehand code): the Allegro's fingertip Jacobians (LOCAL_WORLD_ALIGNED,
linear rows) at the reference grasp, the hypothetical fingertip velocities
`J_HG q̇'` of the glove's joint rates superposed through the binding
(`sign * gain` per bound hand joint), the contact model
`v_i = v + ω × (r_i − p_o)` about the fingertips' centroid, and the object
twist `[v; ω]` as its least-squares (minimum-norm) solution. Written: the
contacts and centre, the twist for random glove rates, and for a few target
object rates ω the minimum-norm glove rates that produce them (the inputs
crates/intent/tests/estimator.rs feeds the estimator).

    .venv/bin/python scripts/gen_intent_fixtures.py          # write
    .venv/bin/python scripts/gen_intent_fixtures.py --check  # compare

--check regenerates in memory and compares with the committed file (to TOL);
exit 1 on any difference. python/tests/test_intent_fixtures.py runs it.
"""

from __future__ import annotations

import argparse
import json
import sys
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

REPO = Path(__file__).resolve().parent.parent
FIXTURE = REPO / "crates" / "intent" / "tests" / "fixtures" / "paper_estimator.json"
HAND_URDF = REPO / "urdf" / "allegro_hand_right.urdf"
GLOVE_URDF = REPO / "urdf" / "dexmo_glove_left.urdf"
BINDING = REPO / "crates" / "intent" / "bindings" / "dexmo_to_allegro.toml"
# The Allegro reference grasp (rad, joint_0..joint_15), as documented for
# telehand_intent::ALLEGRO_REFERENCE; the Rust test checks they agree.
REFERENCE = [0.0, 0.6, 0.6, 0.4, 0.0, 0.6, 0.6, 0.4, 0.0, 0.6, 0.6, 0.4, 1.2, 0.6, 0.4, 0.5]
# Object rates (rad/s) the estimator tests drive.
TARGET_RATES = [[0.4, 0.0, 0.0], [0.0, -0.5, 0.0], [0.0, 0.0, 0.3], [0.04, 0.15, -0.02]]
SEED = 2024
N_CASES = 20
TOL = 1e-12


def movable_joints(urdf: Path) -> list[str]:
    """The URDF's movable joints in the order the file declares them: the
    order of telehand's q vectors and of the glove's encoders. (Pinocchio
    orders its joints otherwise, children by link name: joint_12 before
    joint_4; little before middle.)"""
    return [j.get("name") for j in ET.parse(urdf).getroot().findall("joint") if j.get("type") != "fixed"]


def skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def generate() -> dict:
    hand = pin.buildModelFromUrdf(str(HAND_URDF))
    glove = pin.buildModelFromUrdf(str(GLOVE_URDF))
    binding = tomllib.loads(BINDING.read_text())
    data = hand.createData()
    hand_joints = movable_joints(HAND_URDF)
    assert hand_joints == [f"joint_{i}" for i in range(16)] and hand.nq == 16
    q = np.zeros(hand.nq)
    for name, value in zip(hand_joints, REFERENCE):
        q[hand.joints[hand.getJointId(name)].idx_q] = value
    pin.framesForwardKinematics(hand, data, q)
    pin.computeJointJacobians(hand, data, q)
    # Glove encoder order: the glove URDF's declaration order.
    encoders = movable_joints(GLOVE_URDF)
    k = len(encoders)
    assert k == glove.nv == 11
    chains = binding["chains"]
    p = len(chains)
    j_hg = np.zeros((3 * p, k))
    contacts = []
    for c, chain in enumerate(chains):
        frame = hand.getFrameId(chain["hand_tip"])
        jac = pin.getFrameJacobian(hand, data, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
        contacts.append(data.oMf[frame].translation.copy())
        for b in chain["binds"]:
            g = encoders.index(b["glove"])
            for h, gain in zip(b["hand"], b["gain"]):
                hv = hand.joints[hand.getJointId(h)].idx_v
                j_hg[3 * c : 3 * c + 3, g] += b["sign"] * gain * jac[:, hv]
    contacts = np.array(contacts)
    centre = contacts.mean(axis=0)
    j_o = np.zeros((3 * p, 6))
    for c, r in enumerate(contacts):
        j_o[3 * c : 3 * c + 3, :3] = np.eye(3)
        j_o[3 * c : 3 * c + 3, 3:] = -skew(r - centre)
    assert np.linalg.matrix_rank(j_o) == 6

    def twist(qdot: np.ndarray) -> np.ndarray:
        return np.linalg.lstsq(j_o, j_hg @ qdot, rcond=None)[0]

    rng = np.random.default_rng(SEED)
    cases = []
    for _ in range(N_CASES):
        qdot = rng.normal(size=k)
        cases.append({"glove_rates": qdot.tolist(), "twist": twist(qdot).tolist()})
    # ω as a linear map of the glove rates; the minimum-norm rates for each target.
    angular = np.column_stack([twist(e)[3:] for e in np.eye(k)])
    rates = []
    for w in TARGET_RATES:
        qdot = np.linalg.pinv(angular) @ np.array(w)
        assert np.allclose(angular @ qdot, w, atol=1e-12)
        rates.append({"omega": w, "glove_rates": qdot.tolist()})
    return {
        "generator": "scripts/gen_intent_fixtures.py (Pinocchio " + pin.__version__ + ")",
        "hand_reference": REFERENCE,
        "tips": [c["hand_tip"] for c in chains],
        "contacts": contacts.tolist(),
        "centre": centre.tolist(),
        "cases": cases,
        "target_rates": rates,
    }


def compare(new, old, path="$") -> list[str]:
    if isinstance(new, dict) and isinstance(old, dict):
        if new.keys() != old.keys():
            return [f"{path}: keys {sorted(new)} != {sorted(old)}"]
        return [d for key in new if key != "generator" for d in compare(new[key], old[key], f"{path}.{key}")]
    if isinstance(new, list) and isinstance(old, list):
        if len(new) != len(old):
            return [f"{path}: length {len(new)} != {len(old)}"]
        return [d for i, (a, b) in enumerate(zip(new, old)) for d in compare(a, b, f"{path}[{i}]")]
    if isinstance(new, float) or isinstance(old, float):
        return [] if abs(new - old) <= TOL * max(1.0, abs(old)) else [f"{path}: {new} != {old}"]
    return [] if new == old else [f"{path}: {new!r} != {old!r}"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed fixture instead of writing it")
    args = ap.parse_args(argv)
    new = generate()
    if args.check:
        diffs = compare(new, json.loads(FIXTURE.read_text()))
        for d in diffs[:20]:
            print(f"{FIXTURE.name}: {d}", file=sys.stderr)
        return 1 if diffs else 0
    FIXTURE.write_text(json.dumps(new, indent=1) + "\n")
    print(f"wrote {FIXTURE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
