"""The ONNX policy as Python's ONNX tools see it.

`tests/data/policy_fixture/` holds a small policy (P = 16) written by ocean-nav's exporter with
seeded random weights, two network inputs (one random, one recorded along a mission) and the
Rust reference forward pass's outputs for them; `cargo test --test policy_onnx` checks that the
fixture is exactly what the exporter writes today. The shipped model (models/policy.onnx) is
checked too once it exists.
"""

import json
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import pytest

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = ROOT / "tests" / "data" / "policy_fixture"
SHIPPED = ROOT / "models" / "policy.onnx"


def load_fixture():
    meta = json.loads((FIXTURE / "reference.json").read_text())
    n, t, p, v = meta["n"], meta["history_length"], meta["patch_size"], meta["vehicle_features"]
    field = np.fromfile(FIXTURE / "field.f32", dtype="<f4").reshape(n, t, 3, p, p)
    vehicle = np.fromfile(FIXTURE / "vehicle.f32", dtype="<f4").reshape(n, t, v)
    return meta, field, vehicle


def contract_of(model):
    entries = {p.key: p.value for p in model.metadata_props}
    assert "ocean_nav.policy" in entries, "the model carries no ocean_nav.policy metadata"
    return json.loads(entries["ocean_nav.policy"])


def test_checker_accepts_the_fixture_with_full_check():
    model = onnx.load(FIXTURE / "policy_p16.onnx")
    onnx.checker.check_model(model, full_check=True)
    contract = contract_of(model)
    assert contract["schema_version"] == 1
    assert contract["patch_size"] == 16
    assert len(contract["actions"]["turn_rates_radps"]) == contract["network"]["num_actions"]
    assert [i.name for i in model.graph.input] == ["field", "vehicle"]
    assert [o.name for o in model.graph.output] == ["probs", "logits"]


def test_python_onnxruntime_agrees_with_the_rust_reference():
    meta, field, vehicle = load_fixture()
    session = ort.InferenceSession(str(FIXTURE / "policy_p16.onnx"), providers=["CPUExecutionProvider"])
    probs, logits = session.run(["probs", "logits"], {"field": field, "vehicle": vehicle})
    k = meta["num_actions"]
    assert probs.shape == (meta["n"], k)
    np.testing.assert_allclose(probs, np.array(meta["probs"]).reshape(-1, k), rtol=0, atol=1e-5)
    np.testing.assert_allclose(logits, np.array(meta["logits"]).reshape(-1, k), rtol=0, atol=1e-5)
    np.testing.assert_allclose(probs.sum(axis=1), 1.0, atol=1e-6)


def test_batch_dimension_is_free():
    meta, field, vehicle = load_fixture()
    session = ort.InferenceSession(str(FIXTURE / "policy_p16.onnx"), providers=["CPUExecutionProvider"])
    (one,) = session.run(["probs"], {"field": field[1:], "vehicle": vehicle[1:]})
    (many,) = session.run(["probs"], {"field": np.repeat(field, 3, axis=0), "vehicle": np.repeat(vehicle, 3, axis=0)})
    np.testing.assert_allclose(many[5], one[0], atol=1e-6)


@pytest.mark.skipif(not SHIPPED.exists(), reason="models/policy.onnx is not shipped yet")
def test_shipped_model_passes_the_full_check_and_runs():
    model = onnx.load(SHIPPED)
    onnx.checker.check_model(model, full_check=True)
    contract = contract_of(model)
    t, p, v = contract["history_length"], contract["patch_size"], len(contract["vehicle_layout"])
    session = ort.InferenceSession(str(SHIPPED), providers=["CPUExecutionProvider"])
    rng = np.random.default_rng(0)
    field = rng.uniform(-1, 1, (2, t, 3, p, p)).astype(np.float32)
    vehicle = rng.uniform(-1, 1, (2, t, v)).astype(np.float32)
    (probs,) = session.run(["probs"], {"field": field, "vehicle": vehicle})
    assert probs.shape == (2, len(contract["actions"]["turn_rates_radps"]))
    np.testing.assert_allclose(probs.sum(axis=1), 1.0, atol=1e-5)
