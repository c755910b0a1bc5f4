"""Test set-up: import the package from this checkout, and count every call into the C library
so that test_zz_native_coverage.py can check that each declared function was exercised."""

from __future__ import annotations

import collections
import functools
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # the ocean_nav package
sys.path.insert(0, str(HERE))  # c_header

import ocean_nav._native as native  # noqa: E402

CALLS: collections.Counter = collections.Counter()
RAN_MODULES: set[str] = set()


def _counting(name, function):
    @functools.wraps(function)
    def call(*args):
        CALLS[name] += 1
        return function(*args)

    return call


for _name in native.FUNCTIONS:
    setattr(native.lib, _name, _counting(_name, getattr(native.lib, _name)))


def pytest_runtest_logreport(report):
    if report.when == "call":
        RAN_MODULES.add(Path(report.fspath).name)
