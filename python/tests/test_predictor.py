"""Predictor training package: golden vectors not stale, normalisation,
export/load round trip, a tiny training run (test-only stand-in data).

Needs torch, safetensors, matplotlib, tqdm (python/requirements-train.txt);
skipped without torch.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("safetensors")

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python"))

from telehand_train import checksum, export, normalise  # noqa: E402
from telehand_train.data import standin_sequences, windows  # noqa: E402
from telehand_train.models import AttentionCnn, AttentionCnnConfig, Lstm, LstmConfig  # noqa: E402

MODELS = ROOT / "models"
torch.set_num_threads(1)


#: The shipped three-axis models (3 channels, m = 40) and the per-axis ones they replaced (1 channel, m = 20).
SHIPPED = [(MODELS, 3, 40), (MODELS / "per-axis", 1, 20)]


@pytest.mark.parametrize("arch", ["attention_cnn", "lstm"])
@pytest.mark.parametrize("where,channels,m", SHIPPED)
def test_golden_vectors_match_committed_weights(arch, where, channels, m):
    """Regenerates the golden outputs from the committed weights; they must equal the committed file."""
    doc = json.loads((where / f"golden_{arch}.json").read_text())
    model, meta = export.load_model(where / f"{arch}.safetensors")
    assert doc.get("channels", 1) == int(meta["channels"]) == channels
    w = np.array(doc["windows"])
    if channels == 1:
        w = w[..., None]
    assert np.array_equal(w, export.golden_windows(len(w), int(meta["r"]), channels=channels)), "golden windows changed"
    p = export.predict(model, w, float(meta["scale"]), export.cv_window_of(meta))
    assert p.shape[1:] == (m, channels)
    np.testing.assert_allclose(p if channels > 1 else p[..., 0], np.array(doc["predictions"]), rtol=0, atol=1e-6)


@pytest.mark.parametrize("arch", ["attention_cnn", "lstm"])
@pytest.mark.parametrize("where,channels,m", SHIPPED)
def test_shipped_metadata(arch, where, channels, m):
    from safetensors import safe_open

    with safe_open(str(where / f"{arch}.safetensors"), framework="pt") as f:
        meta = f.metadata()
        dtypes = {f.get_slice(k).get_dtype() for k in f.keys()}
    assert meta["format"] == "telehand-predictor" and meta["version"] == "1"
    assert meta["architecture"] == arch and meta["normalisation"] in ("relative_last", "relative_last_cv")
    if meta["normalisation"] == "relative_last_cv":
        assert 1 <= int(meta["cv_window"]) < int(meta["r"])
    assert int(meta["r"]) == 20 and int(meta["m"]) == m and int(meta["channels"]) == channels
    assert float(meta["scale"]) > 0
    assert meta["data_hash"].startswith("sha256:")
    assert dtypes == {"F32"}


def test_normalisation_is_offset_invariant():
    rng = np.random.default_rng(0)
    w = rng.normal(0, 0.1, (5, 20, 1))
    x0, l0 = normalise.normalise(w, 0.05)
    x1, l1 = normalise.normalise(w + 2.5, 0.05)
    np.testing.assert_allclose(x0, x1, atol=1e-6)
    y = rng.normal(size=(5, 20, 1)).astype(np.float32)
    np.testing.assert_allclose(normalise.denormalise(y, l1, 0.05) - 2.5, normalise.denormalise(y, l0, 0.05), atol=1e-12)
    assert np.all(x0[:, -1, :] == 0)


def test_windows_align_future():
    s = [np.arange(50.0)]
    x, y = windows(s, 20, 5, stride=3)
    assert x.shape[1:] == (20, 1) and y.shape[1:] == (5, 1)
    np.testing.assert_array_equal(y[:, 0, 0], x[:, -1, 0] + 1)
    np.testing.assert_array_equal(y[:, -1, 0], x[:, -1, 0] + 5)


@pytest.mark.parametrize("cls,cfg", [(AttentionCnn, AttentionCnnConfig(d_model=8, ff=8, hidden=8, blocks=1)),
                                     (Lstm, LstmConfig(hidden=8))])
def test_export_roundtrip(tmp_path, cls, cfg):
    torch.manual_seed(0)
    m = cls(cfg).eval()
    path = tmp_path / "m.safetensors"
    export.save_model(m, path, 0.05, {"file": "x"}, {"epochs": 0}, "sha256:0")
    m2, meta = export.load_model(path)
    w = export.golden_windows(4, 20)
    np.testing.assert_array_equal(export.predict(m, w, 0.05), export.predict(m2, w, 0.05))
    assert json.loads(meta["config"]) == cfg.to_dict()
    assert meta["checksum"].startswith("sha256:") and meta["checksum"] == checksum.verify(path)


@pytest.mark.parametrize("arch", ["attention_cnn", "lstm"])
@pytest.mark.parametrize("where", [MODELS, MODELS / "per-axis"])
def test_shipped_models_carry_their_checksum_and_damage_is_refused(tmp_path, arch, where):
    src = where / f"{arch}.safetensors"
    checksum.verify(src)
    data = bytearray(src.read_bytes())
    rng = np.random.default_rng(19)
    for k in range(20):
        bad = bytearray(data)
        at = int(rng.integers(0, len(bad)))
        bad[at] ^= int(rng.integers(1, 256))
        path = tmp_path / f"{k}.safetensors"
        path.write_bytes(bytes(bad))
        with pytest.raises(ValueError, match=str(path)):
            export.load_model(path)


def test_tiny_training_run_is_deterministic(tmp_path):
    from telehand_train import train

    outs = []
    for k in range(2):
        out = tmp_path / f"run{k}" / "attention_cnn.safetensors"
        train.main(["--arch", "attention_cnn", "--standin", "--out", str(out), "--epochs", "2", "--stride", "20",
                    "--d-model", "8", "--ff", "8", "--dense", "8", "--blocks", "1", "--no-progress", "--lr", "1e-3"])
        from safetensors.numpy import load_file

        outs.append(load_file(str(out)))
        assert out.with_name("attention_cnn_loss.png").exists()
    # weights bit-identical (the metadata differs only in wall-clock seconds)
    assert outs[0].keys() == outs[1].keys()
    for k in outs[0]:
        assert np.array_equal(outs[0][k], outs[1][k]), k


def test_standin_is_test_only_and_smooth():
    s = standin_sequences(3, seed=5)
    assert len(s) == 3 and all(np.all(np.isfinite(x)) for x in s)


def test_three_channel_option():
    seq = [np.stack([np.arange(60.0), -np.arange(60.0), np.zeros(60)], axis=1)]
    x, y = windows(seq, 20, 4, stride=5)
    assert x.shape[1:] == (20, 3) and y.shape[1:] == (4, 3)
    np.testing.assert_array_equal(y[:, 0, 1], x[:, -1, 1] - 1)
    m = AttentionCnn(AttentionCnnConfig(channels=3, m=4, d_model=8, ff=8, hidden=8, blocks=1)).eval()
    xn, last = normalise.normalise(x, 1.0)
    with torch.no_grad():
        assert m(torch.from_numpy(xn)).shape == (len(x), 4, 3)


@pytest.mark.parametrize("cls,cfg", [(AttentionCnn, AttentionCnnConfig(d_model=8, ff=8, hidden=8, blocks=1)),
                                     (Lstm, LstmConfig(hidden=8)),
                                     (AttentionCnn, AttentionCnnConfig(channels=3, m=40, d_model=8, ff=8, hidden=8,
                                                                       blocks=1)),
                                     (Lstm, LstmConfig(channels=3, m=40, hidden=8))])
def test_zero_output_residual_model_is_constant_velocity(tmp_path, cls, cfg):
    """A residual model with its output layer at zero (where training starts) predicts
    θ(t) + k (θ(t) − θ(t−K)) / K exactly, through export and load."""
    from telehand_train.models import zero_output

    torch.manual_seed(0)
    m = cls(cfg).eval()
    zero_output(m)
    path = tmp_path / "cv.safetensors"
    meta = export.save_model(m, path, 0.05, {"file": "x"}, {"epochs": 0}, "sha256:0", cv_window=5)
    assert meta["normalisation"] == "relative_last_cv" and meta["cv_window"] == "5"
    m2, meta2 = export.load_model(path)
    w = export.golden_windows(8, 20, channels=cfg.channels)
    k = np.arange(1, cfg.m + 1)[None, :, None]
    want = w[:, -1:, :] + k * (w[:, -1:, :] - w[:, -6:-5, :]) / 5
    np.testing.assert_allclose(export.predict(m2, w, 0.05, export.cv_window_of(meta2)), want, rtol=0, atol=1e-12)


def test_lookahead_weights_and_gate():
    """Weights equalise the base's residual per lookahead; the gate zeroes exactly the
    outputs that do not beat the base on validation, and the model then predicts the base there."""
    from telehand_train import train

    rng = np.random.default_rng(3)
    y = rng.normal(size=(500, 4, 1)) * np.array([1.0, 2.0, 4.0, 8.0])[None, :, None]
    w = train.lookahead_weights(y)
    assert w.shape == (4, 1) and abs(w.mean() - 1) < 1e-12
    np.testing.assert_allclose(w[:, 0] * np.mean(y[:, :, 0] ** 2, axis=0), (w[0, 0] * np.mean(y[:, 0, 0] ** 2)), rtol=1e-9)

    torch.manual_seed(0)
    m = AttentionCnn(AttentionCnnConfig(m=4, d_model=8, ff=8, hidden=8, blocks=1)).eval()
    x = rng.normal(size=(300, 20, 1)).astype(np.float32)
    with torch.no_grad():
        out = m(torch.from_numpy(x)).numpy()
    # targets: the model's own output at k = 1, 3 (it wins there), noise elsewhere (it loses)
    t = np.where(np.array([True, False, True, False])[None, :, None], out, 0.0).astype(np.float32)
    gated = train.gate_lookaheads(m, x, t)
    assert gated == [[2, 0], [4, 0]]
    with torch.no_grad():
        after = m(torch.from_numpy(x)).numpy()
    assert np.all(after[:, [1, 3], 0] == 0) and np.array_equal(after[:, [0, 2], 0], out[:, [0, 2], 0])
