"""Test set-up: import the package from this checkout and count every call into the C library
(native_calls.py)."""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # the ocean_nav package
sys.path.insert(0, str(HERE))  # c_header, native_calls

import native_calls  # noqa: E402

native_calls.install()


def pytest_runtest_logreport(report):
    if report.when == "call":
        native_calls.RAN_MODULES.add(Path(report.fspath).name)
