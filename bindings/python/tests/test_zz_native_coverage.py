"""Runs last (file order): when the whole suite ran, every C function the binding declares must
have been called at least once by some test."""

from __future__ import annotations

from pathlib import Path

import pytest
from native_calls import CALLS, RAN_MODULES

from ocean_nav import _native as N


def test_every_declared_function_was_exercised():
    modules = {p.name for p in Path(__file__).parent.glob("test_*.py")} - {Path(__file__).name}
    if not modules <= RAN_MODULES:
        pytest.skip(f"only part of the suite ran (missing {sorted(modules - RAN_MODULES)})")
    never = sorted(name for name in N.FUNCTIONS if CALLS[name] == 0)
    assert not never, f"no test calls {never}"
