"""ABI evolution and limits through the binding: every versioned struct's ctypes size is the
library's, a struct of another size is refused (not read past its end), and the memory limit
turns oversized requests into TooLargeError."""

from __future__ import annotations

import ctypes
from pathlib import Path

import pytest

import ocean_nav as on
from ocean_nav import _native as N
from ocean_nav.errors import InvalidArgumentError, TooLargeError, check


def test_every_versioned_struct_has_the_librarys_size_and_sets_it_itself():
    for name in N.VERSIONED_STRUCTS:
        size = ctypes.c_uint32(0)
        check(N.lib.ocean_nav_struct_size(name.encode(), ctypes.byref(size)), "ocean_nav_struct_size")
        cls = N.STRUCTS[name]
        assert size.value == ctypes.sizeof(cls), name
        assert cls().struct_size == ctypes.sizeof(cls), name
    unknown = ctypes.c_uint32(7)
    assert N.lib.ocean_nav_struct_size(b"OceanNavNothing", ctypes.byref(unknown)) == N.Status.INVALID_ARGUMENT
    assert unknown.value == 7


def test_a_struct_of_unknown_size_is_refused_with_both_sizes_in_the_message():
    options = N.OceanNavAnalyticOptions()
    check(N.lib.ocean_nav_analytic_options_default(N.PatternKind.VORTEX, ctypes.byref(options)), "default")
    options.struct_size = ctypes.sizeof(options) - 8
    field = ctypes.POINTER(N.OceanNavField)()
    status = N.lib.ocean_nav_field_new_analytic(ctypes.byref(options), None, 0, ctypes.byref(field))
    assert status == N.Status.INVALID_ARGUMENT
    with pytest.raises(InvalidArgumentError) as e:
        check(status, "ocean_nav_field_new_analytic")
    assert "OceanNavAnalyticOptions.struct_size" in str(e.value) and str(ctypes.sizeof(options)) in str(e.value)


def test_memory_limit_round_trips_and_refuses_tiny_values():
    limit = ctypes.c_uint64(0)
    check(N.lib.ocean_nav_memory_limit(ctypes.byref(limit)), "ocean_nav_memory_limit")
    assert limit.value == 4 << 30
    assert N.lib.ocean_nav_set_memory_limit(10) == N.Status.INVALID_ARGUMENT
    policy = on.Policy(Path(__file__).resolve().parents[3] / "models" / "policy.onnx", backend="builtin")
    # Refused before allocating: an agent whose histories and batch need more than the limit.
    with pytest.raises(TooLargeError, match="memory limit"):
        on.Agent(policy, vehicle_count=65536)
    with pytest.raises(InvalidArgumentError, match="65536"):
        on.Agent(policy, vehicle_count=1_000_000)
    try:
        check(N.lib.ocean_nav_set_memory_limit(1 << 20), "ocean_nav_set_memory_limit")
        with pytest.raises(TooLargeError):
            on.Agent(policy, vehicle_count=64)
    finally:
        check(N.lib.ocean_nav_set_memory_limit(limit.value), "ocean_nav_set_memory_limit")
    on.Agent(policy, vehicle_count=64)
