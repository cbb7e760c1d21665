"""The bindings (telehand._telehand) against the Rust crates' own results
and against Pinocchio; argument checking and the exception hierarchy.

"Rust results" are the values the Rust test suites assert on: the
Pinocchio fixtures the kinematics crate matches to 1e-9, the predictor
golden vectors it matches to 1e-5, and the asserted outcomes of the
crates' doc examples (operator sample count, constant-velocity ramp,
controller closed loop, link delay).
"""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import telehand as th

REPO = Path(__file__).resolve().parents[2]
FIXTURES = REPO / "crates" / "kinematics" / "tests" / "fixtures"


@pytest.fixture(scope="module")
def hand():
    model = th.Model.from_urdf(th.ALLEGRO_URDF)
    return model, th.Data(model)


def _fixture_cases():
    return [("allegro_hand_right.json", th.ALLEGRO_URDF), ("dexmo_glove_left.json", th.GLOVE_URDF)]


# ---------------------------------------------------------------------------
# kinematics vs the committed Pinocchio fixtures (what the Rust tests match)


@pytest.mark.parametrize("fixture,urdf", _fixture_cases())
def test_kinematics_match_fixtures(fixture, urdf):
    fx = json.loads((FIXTURES / fixture).read_text())
    model = th.Model.from_urdf(urdf)
    data = th.Data(model)
    ours = model.joint_names
    # Pinocchio sorts sibling joints by name; ours keep the URDF order.
    perm = [fx["joint_names"].index(n) for n in ours]
    assert len(ours) == len(fx["joint_names"])
    # (total_mass includes the fixed root link, which Pinocchio's leaves out)
    assert model.total_mass > fx["total_mass"]
    np.testing.assert_allclose(model.lower_limits, np.array(fx["joint_limits"]["lower"])[perm])
    np.testing.assert_allclose(model.effort_limits, np.array(fx["joint_limits"]["effort"])[perm])
    refs = {
        "jacobians_world": "world",
        "jacobians_local_world_aligned": "local_world_aligned",
        "jacobians_local": "local",
    }
    for s in fx["samples"]:
        q = np.array(s["q"])[perm]
        v = np.array(s["v"])[perm]
        a = np.array(s["a"])[perm]
        tau_in = np.array(s["tau_in"])[perm]
        th.frames_forward_kinematics(model, data, q)
        for name, f in s["frames"].items():
            p = data.frame_placement(model.frame_id(name))
            np.testing.assert_allclose(p[:3, 3], f["translation"], atol=1e-9)
            np.testing.assert_allclose(p[:3, :3], f["rotation"], atol=1e-9)
        for key, ref in refs.items():
            for name, jac in s[key].items():
                j = th.frame_jacobian(model, data, model.frame_id(name), ref)
                np.testing.assert_allclose(j, np.array(jac)[:, perm], atol=1e-9)
        np.testing.assert_allclose(th.rnea(model, data, q, v, a), np.array(s["rnea"])[perm], atol=1e-9)
        m_fx = np.array(s["crba"])[np.ix_(perm, perm)]
        np.testing.assert_allclose(th.crba(model, data, q), m_fx, atol=1e-9)
        np.testing.assert_allclose(th.compute_generalized_gravity(model, data, q), np.array(s["gravity"])[perm], atol=1e-9)
        np.testing.assert_allclose(th.nonlinear_effects(model, data, q, v), np.array(s["nle"])[perm], atol=1e-9)
        np.testing.assert_allclose(
            th.forward_dynamics(model, data, q, v, tau_in), np.array(s["aba"])[perm], atol=1e-7, rtol=1e-7
        )


# ---------------------------------------------------------------------------
# kinematics vs live Pinocchio at random configurations


def test_kinematics_match_pinocchio_live(hand):
    pin = pytest.importorskip("pinocchio")
    model, data = hand
    pm = pin.buildModelFromUrdf(th.ALLEGRO_URDF)
    pd = pm.createData()
    names = [pm.names[i] for i in range(1, pm.njoints)]
    perm = [names.index(n) for n in model.joint_names]  # ours[k] = pin[perm[k]]
    rng = np.random.default_rng(7)
    lo, hi = model.lower_limits, model.upper_limits
    for _ in range(25):
        q = rng.uniform(lo, hi)
        v = rng.normal(size=16)
        a = rng.normal(size=16)
        qp = np.zeros(16)
        qp[perm] = q
        vp = np.zeros(16)
        vp[perm] = v
        ap = np.zeros(16)
        ap[perm] = a
        pin.framesForwardKinematics(pm, pd, qp)
        th.frames_forward_kinematics(model, data, q)
        for tip in ("index_tip", "middle_tip", "ring_tip", "thumb_tip"):
            fid = pm.getFrameId(tip)
            ours = data.frame_placement(model.frame_id(tip))
            np.testing.assert_allclose(ours[:3, 3], pd.oMf[fid].translation, atol=1e-10)
            np.testing.assert_allclose(ours[:3, :3], pd.oMf[fid].rotation, atol=1e-10)
            jp = pin.computeFrameJacobian(pm, pd, qp, fid, pin.LOCAL_WORLD_ALIGNED)
            j = th.frame_jacobian(model, data, model.frame_id(tip), "local_world_aligned")
            np.testing.assert_allclose(j, jp[:, perm], atol=1e-10)
        np.testing.assert_allclose(th.rnea(model, data, q, v, a), pin.rnea(pm, pd, qp, vp, ap)[perm], atol=1e-10)
        mp = pin.crba(pm, pd, qp)
        mp = np.triu(mp) + np.triu(mp, 1).T
        np.testing.assert_allclose(th.crba(model, data, q), mp[np.ix_(perm, perm)], atol=1e-10)


def test_batch_fk_matches_single_calls(hand):
    model, data = hand
    rng = np.random.default_rng(3)
    qs = rng.uniform(model.lower_limits, model.upper_limits, size=(50, 16))
    fid = model.frame_id("thumb_tip")
    batch = th.frame_placements_batch(model, fid, qs)
    assert batch.shape == (50, 4, 4)
    for q, p in zip(qs, batch):
        th.frames_forward_kinematics(model, data, q)
        np.testing.assert_array_equal(data.frame_placement(fid), p)
    placements = data.frame_placements()
    assert placements.shape == (model.nframes, 4, 4)


def test_so3_maps_round_trip():
    w = np.array([0.3, -0.2, 0.5])
    np.testing.assert_allclose(th.log3(th.exp3(w)), w, atol=1e-12)


# ---------------------------------------------------------------------------
# argument checking and exceptions


def test_exception_hierarchy():
    for cls in (
        th.ShapeError,
        th.DTypeError,
        th.ArgumentError,
        th.ModelError,
        th.GloveError,
        th.IntentError,
        th.SampleRejected,
        th.PredictorError,
        th.ControllerError,
        th.LinkError,
    ):
        assert issubclass(cls, th.TelehandError)
    assert issubclass(th.ShapeError, ValueError)
    assert issubclass(th.ArgumentError, ValueError)
    assert issubclass(th.DTypeError, TypeError)
    assert issubclass(th.SampleRejected, th.IntentError)


def test_bad_arguments_raise_documented_exceptions(hand, tmp_path):
    model, data = hand
    z = np.zeros(16)
    with pytest.raises(th.ShapeError, match=r"q: expected shape \(16,\), got \(3,\)"):
        th.rnea(model, data, np.zeros(3), z, z)
    with pytest.raises(th.ShapeError, match=r"expected shape \(16,\), got \(4, 4\)"):
        th.frames_forward_kinematics(model, data, np.zeros((4, 4)))
    with pytest.raises(th.DTypeError, match="float64, got int64"):
        th.crba(model, data, np.zeros(16, dtype=np.int64))
    with pytest.raises(th.DTypeError, match="float64, got float32"):
        th.crba(model, data, np.zeros(16, dtype=np.float32))
    with pytest.raises(th.DTypeError, match="expected a numpy float64 array"):
        th.crba(model, data, "not an array")
    # lists are converted
    assert th.compute_generalized_gravity(model, data, [0.0] * 16).shape == (16,)
    with pytest.raises(th.ArgumentError, match="no frame named 'nope'"):
        model.frame_id("nope")
    with pytest.raises(th.ArgumentError, match="reference frame"):
        th.frame_jacobian(model, data, 0, "sideways")
    with pytest.raises(th.ArgumentError, match="out of range"):
        data.frame_placement(10_000)
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent link='a'/><child link='b'/></joint></robot>")
    with pytest.raises(th.ModelError, match="bad.urdf"):
        th.Model.from_urdf(bad)
    with pytest.raises(th.ModelError, match="cannot read"):
        th.Model.from_urdf(tmp_path / "missing.urdf")
    glove = th.Model.from_urdf(th.GLOVE_URDF)
    with pytest.raises(th.ArgumentError, match="another model"):
        th.frames_forward_kinematics(glove, data, np.zeros(glove.nq))
    with pytest.raises(th.ArgumentError, match="operator profile"):
        th.Operator(profile="nobody")
    with pytest.raises(th.ArgumentError, match="axis"):
        th.Operator(axis="w")
    with pytest.raises(th.PredictorError, match="missing.safetensors"):
        th.Predictor.load(tmp_path / "missing.safetensors")
    p = th.Predictor.constant_velocity()
    with pytest.raises(th.PredictorError, match="non-finite"):
        p.push(0, float("nan"))
    with pytest.raises(th.ArgumentError, match="lookahead"):
        p.predict(0)
    with pytest.raises(th.ShapeError, match="windows"):
        th.IntentPredictor.load(Path(th.MODELS_DIR) / "attention_cnn.safetensors").predict_batch(np.zeros((2, 5, 3)), 1)
    with pytest.raises(th.PredictorError, match="3-channel model"):
        th.Predictor.load(Path(th.MODELS_DIR) / "attention_cnn.safetensors")
    with pytest.raises(th.PredictorError, match="non-finite"):
        th.IntentPredictor.hold().push(0, [0.0, float("nan"), 0.0])
    with pytest.raises(th.LinkError, match="unknown link profile"):
        th.Channel("carrier-pigeon")
    with pytest.raises(th.ArgumentError, match="needs `side`"):
        th.ObjectModel("cube", 0.05, 0.5)
    with pytest.raises(th.ControllerError, match="cannot reach"):
        th.Grasp.tripod(model, th.ObjectModel("sphere", 0.05, 0.5, radius=0.2))
    grasp = th.Grasp.tripod(model, th.ObjectModel("sphere", 0.05, 0.5, radius=0.035))
    with pytest.raises(th.ArgumentError, match="config"):
        th.HandController(model, grasp, {"impedance": {"no_such_gain": 1.0}})
    ctrl = th.HandController(model, grasp)
    with pytest.raises(th.ShapeError, match="object_pose"):
        ctrl.step(0.0, z, z, np.eye(3))
    est = th.IntentEstimator()
    s = th.GloveSample(0, 0, np.full(11, np.nan))
    with pytest.raises(th.SampleRejected, match="not finite"):
        est.step(s)
    assert est.counts()["non_finite"] == 1
    with pytest.raises(th.ShapeError, match="encoders"):
        th.GloveSample(0, 0, np.zeros(10))


# ---------------------------------------------------------------------------
# the other crates: the values their Rust tests and doc examples assert


def test_operator_matches_rust_doc_example():
    op = th.Operator(profile="tremor", shape="cube", size=0.055, axis="x", duration=0.5, rate=100.0, seed=1)
    n = 0
    while (s := op.next_sample()) is not None:
        assert np.all(np.isfinite(s.encoders)) and s.has_truth
        n += 1
    assert n == 50 and op.is_exhausted
    # the batch form gives the same samples
    a = th.Operator(profile="tremor", duration=0.5, seed=1).samples()
    b = th.Operator(profile="tremor", duration=0.5, seed=1)
    first = b.next_sample()
    assert first is not None
    np.testing.assert_array_equal(a["encoders"][0], first.encoders)
    assert a["encoders"].shape == (50, 11) and a["stamp_ns"].dtype == np.uint64
    assert set(th.operator_profiles()) >= {"steady", "tremor"}


def test_estimator_batch_equals_steps_and_rust_doc_example():
    # crates/intent doc example: ten index-flexion samples are accepted.
    neutral = np.array([0.0, 0.7, 0.0, 0.7, 0.0, 0.7, 0.0, 0.7, 0.6, 0.35, 0.3])
    est = th.IntentEstimator()
    enc = neutral.copy()
    for k in range(10):
        enc[1] += 0.01
        est.step(th.GloveSample(k, k * 10_000_000, enc))
    assert est.counts()["accepted"] == 10
    data = th.Operator(profile="steady", axis="z", duration=3.0, seed=4).samples()
    e1, e2 = th.IntentEstimator(), th.IntentEstimator()
    batch = e1.run(data["stamp_ns"], data["encoders"])
    for i in range(len(batch)):
        e = e2.step(th.GloveSample(i, int(data["stamp_ns"][i]), data["encoders"][i]))
        np.testing.assert_array_equal(e.theta, batch[i])


def test_predictors_match_golden_vectors():
    for name in ("attention_cnn", "lstm"):
        # the shipped three-axis model: one pass for θx, θy, θz
        g = json.loads((REPO / "models" / f"golden_{name}.json").read_text())
        p3 = th.IntentPredictor.load(REPO / "models" / g["model"])
        w = np.array(g["windows"])
        want = np.array(g["predictions"])
        assert w.shape[2] == 3 and p3.max_lookahead == want.shape[1] == 40
        for m in (1, 5, p3.max_lookahead):
            np.testing.assert_allclose(p3.predict_batch(w, m), want[:, m - 1], atol=1e-5)
        p3.reset()
        for i, x in enumerate(w[0]):
            assert p3.predict(1) is None
            p3.push(i * 10_000_000, x)
        np.testing.assert_allclose(p3.predict(40), want[0, 39], atol=1e-5)
        # the per-axis model it replaced, one axis at a time
        g = json.loads((REPO / "models" / "per-axis" / f"golden_{name}.json").read_text())
        p = th.Predictor.load(REPO / "models" / "per-axis" / g["model"])
        w = np.array(g["windows"])
        want = np.array(g["predictions"])
        for m in (1, 5, p.max_lookahead):
            got = p.predict_batch(w, m)
            np.testing.assert_allclose(got, want[:, m - 1], atol=1e-5)
        # push/predict gives the batch's value
        p.reset()
        for i, x in enumerate(w[0]):
            p.push(i * 10_000_000, float(x))
        assert p.predict(1) == pytest.approx(want[0, 0], abs=1e-5)


def test_constant_velocity_matches_rust_doc_example():
    p = th.Predictor.constant_velocity(2, 20)
    for i in range(10):
        p.push(i * 10_000_000, 0.01 * i)
    assert p.predict(5) == pytest.approx(0.14, abs=1e-12)
    assert th.Predictor.hold().name and th.Predictor.kalman().max_lookahead == 20


def test_controller_closed_loop_matches_rust_doc_example(hand):
    # crates/controller doc example: 0.1 rad about z, 500 ms at 1 kHz, error < 0.1.
    model, _ = hand
    grasp = th.Grasp.tripod(model, th.ObjectModel("sphere", 0.05, 0.5, radius=0.035))
    plant = th.HandPlant(model, grasp)
    ctrl = th.HandController(model, grasp)
    start = plant.object_pose()
    assert start is not None
    np.testing.assert_allclose(start, grasp.reference_pose, atol=1e-5)
    np.testing.assert_allclose(plant.q(), grasp.q_ref, atol=1e-12)
    goal = start.copy()
    goal[:3, :3] = th.exp3([0.0, 0.0, 0.1]) @ start[:3, :3]
    for ms in range(500):
        t = ms * 1e-3
        ctrl.set_goal(goal, t)
        pose = plant.object_pose()
        tau = ctrl.step(t, plant.q(), plant.v(), pose)
        plant.step(tau, 1e-3)
    assert np.linalg.norm(ctrl.orientation_error) < 0.1
    assert ctrl.watchdog_state == "tracking"
    assert grasp.contacts["points"].shape == (3, 3)


def test_link_matches_rust_doc_example():
    ch = th.Channel("5g", 42)
    for i in range(100):
        now = 10_000_000 * i
        ch.push(("msg", i), now)
        for msg, sent, delivered, _dup, _bad in ch.pop_ready(now):
            assert delivered <= now and msg[1] == (sent // 10_000_000)
    ch.pop_ready(2**63)
    s = ch.stats()
    assert s["sent"] == 100 and s["delivered"] + s["lost"] == 100
    assert s["reordered"] == 0
    assert abs(s["delay_mean_ms"] - 20.0) < 2.0
    link = th.Link("5g", 1)
    assert link.forward.profile_name == link.backward.profile_name


def test_dataset_export(tmp_path):
    out = tmp_path / "d.safetensors"
    counts = th.export_dataset(out, operators=3, seconds=0.2, repeats=1, seed=5)
    assert out.stat().st_size > 0 and sum(counts.values()) > 0


def test_msgs():
    assert th.service_names()["HAND_COMMAND"] == "telehand/slave/hand_command"
    assert th.message_sizes()["HandState"] > 0 and th.HAND_JOINTS == 16


def test_gil_released_during_batch_calls(hand):
    """A Python thread keeps running while a long batch runs in Rust.

    With the GIL held the ticker could not run at all during the batch. No
    speed is asserted: the batch is made long enough (doubled until it
    spans many of the ticker's sleeps) for the ticker to have had its turns.
    """
    model, _ = hand
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=ticker)
    t.start()
    try:
        n = 50_000
        while True:
            qs = np.tile(model.neutral(), (n, 1))
            n0, t0 = len(ticks), time.perf_counter()
            th.frame_placements_batch(model, model.frame_id("index_tip"), qs)
            dt, n1 = time.perf_counter() - t0, len(ticks)
            if dt > 0.05 or n >= 6_400_000:
                break
            n *= 2
    finally:
        stop.set()
        t.join()
    assert n1 - n0 >= 3, (n1 - n0, dt, n)


def test_grasp_build_from_the_tripod_spec_equals_tripod(hand):
    model, _ = hand
    obj = th.ObjectModel("sphere", 0.05, 0.5, radius=0.03)
    spec = th.Grasp.tripod_spec(obj)
    assert [c[0] for c in spec["contacts"]] == ["index", "middle", "thumb"]
    built, tripod = th.Grasp.build(model, spec), th.Grasp.tripod(model, obj)
    np.testing.assert_allclose(built.q_ref, tripod.q_ref, atol=1e-12)
    np.testing.assert_allclose(built.reference_pose, tripod.reference_pose, atol=1e-12)
    # an edited spec moves the contacts: each tip touches where its ray leaves the sphere
    spec["contacts"][0][1] = [-0.05, 0.45, 1.0]
    g = th.Grasp.build(model, spec)
    d = np.array([-0.05, 0.45, 1.0])
    np.testing.assert_allclose(g.contacts["points"][0], 0.03 * d / np.linalg.norm(d), atol=1e-12)
    data = th.Data(model)
    th.frames_forward_kinematics(model, data, g.q_ref)
    tip = data.frame_placement(model.frame_id("index_tip"))[:3, 3]
    want = g.reference_pose[:3, :3] @ g.contacts["tip_centres"][0] + g.reference_pose[:3, 3]
    assert np.linalg.norm(tip - want) < 5e-4


def test_grasp_build_rejects_bad_specs(hand):
    hand, _ = hand
    obj = th.ObjectModel("cube", 0.05, 0.5, side=0.05)
    spec = th.Grasp.tripod_spec(obj)
    with pytest.raises(th.ArgumentError, match="grasp spec"):
        th.Grasp.build(hand, {**spec, "centre": [0.1, 0.0]})
    with pytest.raises(th.ArgumentError, match="grasp spec"):
        th.Grasp.build(hand, {**spec, "contacts": [["pinky", [0, 0, 1]]] + spec["contacts"][1:]})
    with pytest.raises(th.ArgumentError, match="grasp spec"):
        th.Grasp.build(hand, {**spec, "typo": 1})
    with pytest.raises(th.ControllerError, match="cannot reach"):
        th.Grasp.build(hand, {**spec, "centre": [0.3, 0.0, 0.2]})


def test_ipc_mirrors_match_the_rust_wire_types():
    pytest.importorskip("iceoryx2")
    import ctypes

    from telehand import ipc

    ipc.check_layout()  # raises on any size, type-name or field-offset mismatch
    layouts = th.message_layouts()
    for t in (ipc.Header, ipc.PoseMsg, ipc.HandCommand, ipc.HandState, ipc.Heartbeat, ipc.StageStats, ipc.HapticFeedback):
        assert ipc.layout_of(t) == [tuple(f) for f in layouts[t.__name__]], t.__name__
    # Offsets the daemon's peers rely on, from the struct definitions (a
    # header of two u64, then the fields in order, no padding).
    state = dict((n, o) for n, o, _ in layouts["HandState"])
    assert (state["header"], state["intent_seq"], state["q"], state["qd"]) == (0, 16, 24, 24 + 16 * 8)
    assert state["object"] == 24 + 3 * 16 * 8
    # A mirror with two fields swapped has the same size and names, and is caught.
    class Swapped(ctypes.Structure):
        _fields_ = [("header", ipc.Header), ("pid", ctypes.c_uint32), ("stage", ctypes.c_uint32)]

    assert ctypes.sizeof(Swapped) == th.message_sizes()["Heartbeat"]
    assert ipc.layout_of(Swapped) != [tuple(f) for f in layouts["Heartbeat"]]
    assert th.message_type_names()["HandState"] == ipc.HandState.type_name() == "telehand/HandState"
    assert ctypes.sizeof(ipc.HandCommand) == th.message_sizes()["HandCommand"]
    assert th.service_names()["PLANT_STATE"] == "telehand/plant/state"
