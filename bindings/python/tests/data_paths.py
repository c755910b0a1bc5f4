"""Where the tests find shared inputs: the real ocean files (beside the project in CI, else
/work/shared), the policy fixture and the shipped model."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
POLICY_FIXTURE = ROOT / "tests" / "data" / "policy_fixture" / "policy_p16.onnx"
SHIPPED_MODEL = ROOT / "models" / "policy.onnx"


def ocean_data(name: str) -> Path:
    """A file of the shared ocean data; skips the test when neither location has it."""
    for base in (ROOT.parent / "shared" / "data" / "ocean", Path("/work/shared/data/ocean")):
        if (base / name).exists():
            return base / name
    pytest.fail(f"{name} not found beside the project (../shared/data/ocean) nor in /work/shared/data/ocean")
