"""The Pinocchio reference of the paper estimator in crates/intent/tests/fixtures.

crates/intent/tests/estimator.rs checks the Rust estimator against
`paper_estimator.json`; here the committed file is checked against a fresh
in-memory regeneration (so it cannot go stale when a URDF or the binding
changes) and against properties that follow from its definition alone.
"""

from __future__ import annotations

import importlib.util
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pinocchio")

REPO = Path(__file__).resolve().parents[2]


def _load_generator():
    path = REPO / "scripts" / "gen_intent_fixtures.py"
    spec = importlib.util.spec_from_file_location("gen_intent_fixtures", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


gen = _load_generator()


@pytest.fixture(scope="module")
def committed():
    return json.loads(gen.FIXTURE.read_text())


def test_fixture_matches_fresh_regeneration(committed):
    diffs = gen.compare(gen.generate(), committed)
    assert not diffs, "stale fixture; rerun scripts/gen_intent_fixtures.py:\n" + "\n".join(diffs[:20])


def test_fixture_is_consistent(committed):
    binding = tomllib.loads(gen.BINDING.read_text())
    assert committed["tips"] == [c["hand_tip"] for c in binding["chains"]]
    contacts = np.array(committed["contacts"])
    assert contacts.shape == (len(committed["tips"]), 3)
    np.testing.assert_allclose(committed["centre"], contacts.mean(axis=0), atol=1e-15)
    assert len(committed["cases"]) == gen.N_CASES
    for case in committed["cases"]:
        assert len(case["glove_rates"]) == 11 and len(case["twist"]) == 6
        assert np.isfinite(case["twist"]).all()
    # The twist is linear in the glove rates: the target-rate entries, which
    # are the minimum-norm rates for ω, and the random cases agree on the map
    # from rates to ω (least squares over the 20 cases recovers a 3x11 map
    # that sends each target's rates to its ω).
    q = np.array([c["glove_rates"] for c in committed["cases"]])  # 20 x 11
    w = np.array([c["twist"][3:] for c in committed["cases"]])  # 20 x 3
    m = np.linalg.lstsq(q, w, rcond=None)[0].T  # 3 x 11
    np.testing.assert_allclose(q @ m.T, w, atol=1e-12)
    for entry in committed["target_rates"]:
        np.testing.assert_allclose(m @ np.array(entry["glove_rates"]), entry["omega"], atol=1e-10)
        # minimum norm: the rates lie in the row space of the map
        r = np.array(entry["glove_rates"])
        proj = m.T @ np.linalg.lstsq(m.T, r, rcond=None)[0]
        np.testing.assert_allclose(proj, r, atol=1e-10)
