"""Counts every call into the C library made through ``ocean_nav._native.lib`` during the test
session, so test_zz_native_coverage.py can check that each declared function was exercised."""

from __future__ import annotations

import collections
import functools

import ocean_nav._native as native

CALLS: collections.Counter = collections.Counter()
RAN_MODULES: set[str] = set()


def _counting(name, function):
    @functools.wraps(function)
    def call(*args):
        CALLS[name] += 1
        return function(*args)

    return call


def install() -> None:
    """Wraps each declared function once (idempotent)."""
    for name in native.FUNCTIONS:
        current = getattr(native.lib, name)
        if not getattr(current, "_counted", False):
            wrapped = _counting(name, current)
            wrapped._counted = True
            setattr(native.lib, name, wrapped)
