"""The URDFs in urdf/ and the Pinocchio fixtures in crates/kinematics/tests/fixtures.

(a) Every committed fixture equals a fresh in-memory regeneration (so the
    fixtures cannot go stale silently when a URDF changes).
(b) URDF facts checked independently of the generator: joint names and
    count, limits from reference/allegro-hand.md, fingertip positions against
    a hand-written chain of transforms, masses as stated in urdf/README.md,
    and the glove's handedness.
"""

from __future__ import annotations

import importlib.util
import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

REPO = Path(__file__).resolve().parents[2]
ALLEGRO = REPO / "urdf" / "allegro_hand_right.urdf"
GLOVE = REPO / "urdf" / "dexmo_glove_left.urdf"


def _load_generator():
    path = REPO / "scripts" / "gen_kinematics_fixtures.py"
    spec = importlib.util.spec_from_file_location("gen_kinematics_fixtures", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


gen = _load_generator()


# --------------------------------------------------------------------------
# small SE(3) helpers, written out here rather than taken from pinocchio


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rpy(r, p, y):
    """URDF convention: fixed-axis roll, then pitch, then yaw."""
    return rot_z(y) @ rot_y(p) @ rot_x(r)


def T(xyz=(0, 0, 0), R=None):
    out = np.eye(4)
    out[:3, 3] = xyz
    if R is not None:
        out[:3, :3] = R
    return out


def axis_angle(axis, a):
    k = np.asarray(axis, float)
    k = k / np.linalg.norm(k)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def chain(steps):
    """steps: list of 4x4 transforms, multiplied left to right."""
    out = np.eye(4)
    for s in steps:
        out = out @ s
    return out


def pin_frame(model, q, name):
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.asarray(q, float))
    M = data.oMf[model.getFrameId(name, pin.FrameType.BODY)]
    return M.homogeneous


def q_of(model, values: dict):
    q = np.zeros(model.nq)
    for name, val in values.items():
        q[model.joints[model.getJointId(name)].idx_q] = val
    return q


@pytest.fixture(scope="module")
def allegro():
    return pin.buildModelFromUrdf(str(ALLEGRO))


@pytest.fixture(scope="module")
def glove():
    return pin.buildModelFromUrdf(str(GLOVE))


# --------------------------------------------------------------------------
# (a) fixtures are current


@pytest.mark.parametrize("name", list(gen.MODELS))
def test_fixture_matches_fresh_regeneration(name):
    committed = json.loads(gen.fixture_path(name).read_text())
    fresh = gen.generate(name)
    diffs = gen.compare(fresh, committed, tol=1e-12)
    assert not diffs, "stale fixture; rerun scripts/gen_kinematics_fixtures.py:\n" + "\n".join(diffs)


@pytest.mark.parametrize("name", list(gen.MODELS))
def test_fixture_schema(name):
    fx = json.loads(gen.fixture_path(name).read_text())
    assert list(fx) == [
        "urdf", "pinocchio_version", "seed", "gravity", "joint_names", "frame_names",
        "jacobian_frames", "total_mass", "joint_limits", "samples",
    ]
    assert fx["urdf"] == gen.MODELS[name][0]
    assert fx["seed"] == 12345 and fx["gravity"] == [0.0, 0.0, -9.81]
    n = len(fx["joint_names"])
    assert n == gen.MODELS[name][1]
    assert len(fx["samples"]) == 20
    for key in ("lower", "upper", "effort", "velocity"):
        assert len(fx["joint_limits"][key]) == n
    links = [ln.get("name") for ln in ET.parse(REPO / fx["urdf"]).getroot().findall("link")]
    assert sorted(fx["frame_names"]) == sorted(links)
    assert fx["jacobian_frames"] == [f for f in fx["frame_names"] if f.endswith("_tip")]
    lo, hi = np.array(fx["joint_limits"]["lower"]), np.array(fx["joint_limits"]["upper"])
    for s in fx["samples"]:
        q = np.array(s["q"])
        assert np.all(q >= lo) and np.all(q <= hi)
        for key in ("v", "a", "tau_in", "rnea", "gravity", "nle", "aba"):
            assert len(s[key]) == n
        for key in ("crba", "coriolis_matrix"):
            assert np.array(s[key]).shape == (n, n)
        M = np.array(s["crba"])
        assert np.array_equal(M, M.T)
        assert np.all(np.linalg.eigvalsh(M) > 0)
        assert set(s["frames"]) == set(fx["frame_names"])
        for key in ("jacobians_world", "jacobians_local_world_aligned", "jacobians_local"):
            assert list(s[key]) == fx["jacobian_frames"]
            for J in s[key].values():
                assert np.array(J).shape == (6, n)
        for fr in s["frames"].values():
            R = np.array(fr["rotation"])
            assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)


# --------------------------------------------------------------------------
# (b) Allegro facts, from reference/allegro-hand.md

FINGER_LIMITS = [(-0.47, 0.47), (-0.196, 1.61), (-0.174, 1.709), (-0.227, 1.618)]
ALLEGRO_LIMITS = {
    **{f"joint_{b + k}": FINGER_LIMITS[k] for b in (0, 4, 8) for k in range(4)},
    "joint_12": (0.263, 1.396),
    "joint_13": (-0.105, 1.163),
    "joint_14": (-0.189, 1.644),
    "joint_15": (-0.162, 1.719),
}
ALLEGRO_Q_ORDER = [f"joint_{i}" for i in (0, 1, 2, 3, 12, 13, 14, 15, 4, 5, 6, 7, 8, 9, 10, 11)]


def test_allegro_joints_and_limits(allegro):
    names = list(allegro.names)[1:]
    assert allegro.nq == allegro.nv == 16
    assert sorted(names) == sorted(ALLEGRO_LIMITS)
    assert names == ALLEGRO_Q_ORDER  # Pinocchio's (name-sorted) chain order
    for n in names:
        iq = allegro.joints[allegro.getJointId(n)].idx_q
        lo, hi = ALLEGRO_LIMITS[n]
        assert allegro.lowerPositionLimit[iq] == lo
        assert allegro.upperPositionLimit[iq] == hi
        assert 0.225 <= allegro.effortLimit[iq] <= 0.562
        assert allegro.velocityLimit[iq] == 7.0
        assert 0 < allegro.damping[iq] < 0.1 and 0 < allegro.friction[iq] < 0.1


def allegro_index_tip(q0, q1, q2, q3):
    return chain([
        T((0, 0.0435, -0.001542), rpy(-0.08726646255, 0, 0)), T(R=rot_z(q0)),
        T((0, 0, 0.0164)), T(R=rot_y(q1)),
        T((0, 0, 0.054)), T(R=rot_y(q2)),
        T((0, 0, 0.0384)), T(R=rot_y(q3)),
        T((0, 0, 0.0267)),
    ])


def allegro_thumb_tip(q12, q13, q14, q15):
    return chain([
        T((-0.0182, 0.019333, -0.045987), rpy(0, -1.65806278845, -1.5707963259)),
        T(R=axis_angle((-1, 0, 0), q12)),
        T((-0.027, 0.005, 0.0399)), T(R=rot_z(q13)),
        T((0, 0, 0.0177)), T(R=rot_y(q14)),
        T((0, 0, 0.0514)), T(R=rot_y(q15)),
        T((0, 0, 0.0423)),
    ])


def test_allegro_tips_at_zero(allegro):
    q = np.zeros(16)
    np.testing.assert_allclose(pin_frame(allegro, q, "index_tip"), allegro_index_tip(0, 0, 0, 0), atol=1e-12)
    np.testing.assert_allclose(pin_frame(allegro, q, "thumb_tip"), allegro_thumb_tip(0, 0, 0, 0), atol=1e-12)
    # middle finger: straight up from (0, 0, 0.0007)
    np.testing.assert_allclose(
        pin_frame(allegro, q, "middle_tip")[:3, 3], [0, 0, 0.0007 + 0.0164 + 0.054 + 0.0384 + 0.0267], atol=1e-12)
    # ring mirrors index across y = 0
    ring = pin_frame(allegro, q, "ring_tip")[:3, 3]
    index = pin_frame(allegro, q, "index_tip")[:3, 3]
    np.testing.assert_allclose(ring, index * [1, -1, 1], atol=1e-12)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(0.0, 1.0), min_size=8, max_size=8))
def test_allegro_tips_random_q(allegro, u):
    lim = [ALLEGRO_LIMITS[f"joint_{j}"] for j in (0, 1, 2, 3, 12, 13, 14, 15)]
    vals = [lo + ui * (hi - lo) for ui, (lo, hi) in zip(u, lim)]
    q = q_of(allegro, {f"joint_{j}": v for j, v in zip((0, 1, 2, 3, 12, 13, 14, 15), vals)})
    np.testing.assert_allclose(pin_frame(allegro, q, "index_tip"), allegro_index_tip(*vals[:4]), atol=1e-12)
    np.testing.assert_allclose(pin_frame(allegro, q, "thumb_tip"), allegro_thumb_tip(*vals[4:]), atol=1e-12)


def test_allegro_tip_links_massless(allegro):
    root = ET.parse(ALLEGRO).getroot()
    for link in root.findall("link"):
        if link.get("name").endswith("_tip"):
            assert link.find("inertial") is None


# --------------------------------------------------------------------------
# (b) glove facts, from the numbers stated in urdf/README.md

HL = 0.190
BUCHHOLZ = {"index": (0.374, 0.245, 0.143, 0.097), "middle": (0.373, 0.266, 0.170, 0.108),
            "ring": (0.336, 0.244, 0.165, 0.107), "little": (0.295, 0.204, 0.117, 0.093)}
THUMB_COEF = (0.251, 0.196, 0.158)
GLOVE_LIMITS = {
    "index_split": (-0.35, 0.35), "middle_split": (-0.26, 0.26),
    "ring_split": (-0.35, 0.35), "little_split": (-0.44, 0.44),
    **{f"{f}_bend": (-0.35, 1.57) for f in ("index", "middle", "ring", "little")},
    "thumb_cmc_abduction": (-0.17, 1.05), "thumb_cmc_flexion": (-0.35, 0.70),
    "thumb_mcp_bend": (-0.17, 0.87),
}
GLOVE_Q_ORDER = ["index_split", "index_bend", "little_split", "little_bend", "middle_split",
                 "middle_bend", "ring_split", "ring_bend", "thumb_cmc_abduction",
                 "thumb_cmc_flexion", "thumb_mcp_bend"]


def test_glove_joints_and_limits(glove):
    names = list(glove.names)[1:]
    assert glove.nq == glove.nv == 11
    assert names == GLOVE_Q_ORDER
    revolute = [j.get("name") for j in ET.parse(GLOVE).getroot().findall("joint") if j.get("type") == "revolute"]
    assert sorted(revolute) == sorted(GLOVE_LIMITS)
    for n in names:
        iq = glove.joints[glove.getJointId(n)].idx_q
        assert (glove.lowerPositionLimit[iq], glove.upperPositionLimit[iq]) == GLOVE_LIMITS[n]


def glove_index_tip(split, bend):
    mc, lp, lm, ld = (c * HL for c in BUCHHOLZ["index"])
    z_mcp = -BUCHHOLZ["middle"][0] * HL + mc
    return chain([
        T((0, -0.022, z_mcp)), T(R=rot_x(split)), T(R=rot_y(bend)),
        T((0, 0, lp), rot_y(0.35)), T((0, 0, lm), rot_y(0.17)), T((0, 0, ld - 0.0075)),
    ])


def glove_thumb_tip(abd, flex, mcp):
    lmc, lp, ld = (c * HL for c in THUMB_COEF)
    return chain([
        T((0.005, -0.020, -0.058), rot_x(0.70)), T(R=rot_y(abd)), T(R=rot_x(-flex)),
        T((0, 0, lmc)), T(R=rot_x(-mcp)),
        T((0, 0, lp), rot_x(-0.17)), T((0, 0, ld - 0.010)),
    ])


def test_glove_tips_hand_computed(glove):
    np.testing.assert_allclose(pin_frame(glove, np.zeros(11), "index_tip"), glove_index_tip(0, 0), atol=1e-9)
    np.testing.assert_allclose(pin_frame(glove, np.zeros(11), "thumb_tip"), glove_thumb_tip(0, 0, 0), atol=1e-9)
    vals = {"index_split": 0.2, "index_bend": 1.0, "thumb_cmc_abduction": 0.6,
            "thumb_cmc_flexion": 0.3, "thumb_mcp_bend": 0.5}
    q = q_of(glove, vals)
    np.testing.assert_allclose(pin_frame(glove, q, "index_tip"), glove_index_tip(0.2, 1.0), atol=1e-9)
    np.testing.assert_allclose(pin_frame(glove, q, "thumb_tip"), glove_thumb_tip(0.6, 0.3, 0.5), atol=1e-9)


def test_glove_is_left_handed(glove, allegro):
    tips = {n: pin_frame(glove, np.zeros(11), n)[:3, 3]
            for n in ("index_tip", "middle_tip", "ring_tip", "little_tip", "thumb_tip")}
    assert tips["index_tip"][1] < 0 and tips["thumb_tip"][1] < 0
    assert tips["index_tip"][1] < tips["middle_tip"][1] < tips["ring_tip"][1] < tips["little_tip"][1]
    # the Allegro is the mirror image: index at +y
    assert pin_frame(allegro, np.zeros(16), "index_tip")[1, 3] > 0
    # bending curls toward the palm side (+x) in both models
    q = q_of(glove, {"index_bend": 1.0})
    assert pin_frame(glove, q, "index_tip")[0, 3] > tips["index_tip"][0] + 0.03
    qa = q_of(allegro, {"joint_1": 1.0})
    assert pin_frame(allegro, qa, "index_tip")[0, 3] > 0.03


# --------------------------------------------------------------------------
# masses as stated in urdf/README.md


def _readme_masses(name):
    text = (REPO / "urdf" / "README.md").read_text()
    m = re.search(rf"`{name}`: total ([0-9.]+) kg \(all links\); pin\.computeTotalMass ([0-9.]+) kg", text)
    assert m, f"urdf/README.md does not state the masses of {name}"
    return float(m.group(1)), float(m.group(2)), len(m.group(1).split(".")[1]), len(m.group(2).split(".")[1])


@pytest.mark.parametrize("name,path", [("allegro_hand_right", ALLEGRO), ("dexmo_glove_left", GLOVE)])
def test_masses_as_stated(name, path):
    model = pin.buildModelFromUrdf(str(path))
    total_urdf = sum(float(m.get("value")) for m in ET.parse(path).getroot().iter("mass"))
    total_all = sum(inertia.mass for inertia in model.inertias)
    total_pin = pin.computeTotalMass(model)
    stated_all, stated_pin, d_all, d_pin = _readme_masses(name)
    assert total_pin > 0 and total_all > total_pin
    assert total_all == pytest.approx(total_urdf, rel=1e-12)
    assert round(total_all, d_all) == stated_all
    assert round(total_pin, d_pin) == stated_pin
    # computeTotalMass leaves out the fixed palm (on the universe joint)
    assert total_all - total_pin == pytest.approx(model.inertias[0].mass, rel=1e-12)
    for i in range(1, model.njoints):
        assert model.inertias[i].mass > 0
    fx = json.loads(gen.fixture_path(name).read_text())
    assert fx["total_mass"] == pytest.approx(total_pin, rel=1e-12)


def test_allegro_inertia_method(allegro):
    """Proximal finger link: a uniform 800 kg/m^3 box 0.0196 x 0.0275 x 0.054."""
    m = 800 * 0.0196 * 0.0275 * 0.054
    I = allegro.inertias[allegro.getJointId("joint_1")]
    assert I.mass == pytest.approx(m, rel=1e-6)
    np.testing.assert_allclose(I.lever, [0, 0, 0.027], atol=1e-12)
    expect = m / 12 * np.array([0.0275**2 + 0.054**2, 0.0196**2 + 0.054**2, 0.0196**2 + 0.0275**2])
    np.testing.assert_allclose(np.diag(I.inertia), expect, rtol=1e-5)
