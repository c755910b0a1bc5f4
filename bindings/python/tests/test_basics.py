"""Version, status strings, the thread's last error, and how statuses become exceptions."""

from __future__ import annotations

import ctypes
import pickle
import threading

import pytest

import ocean_nav as on
from ocean_nav import _native as N


def test_version_is_the_librarys():
    assert on.version() == on.__version__
    assert on.library_path


def test_status_strings_for_every_code_and_unknown_ones():
    assert on.status_str(on.Status.OK) == "ok"
    assert on.status_str(on.Status.ON_LAND) == "on land or inside an obstacle"
    texts = {on.status_str(s) for s in on.Status}
    assert len(texts) == len(on.Status), "each status has its own description"
    assert on.status_str(-1) == on.status_str(10_000) == "unknown status"


def test_every_status_has_an_exception_class():
    for status in on.Status:
        if status is on.Status.OK:
            continue
        cls = on.errors.ERRORS[status]
        assert issubclass(cls, on.OceanNavError) and cls.status is status
    assert issubclass(on.InvalidArgumentError, ValueError)
    assert issubclass(on.OnLandError, ValueError)


def test_check_raises_with_status_function_and_the_librarys_message():
    with pytest.raises(on.InvalidArgumentError) as caught:
        on.analytic_options(99)
    e = caught.value
    assert e.status is on.Status.INVALID_ARGUMENT and e.function == "ocean_nav_analytic_options_default"
    assert "99" in e.message and e.message == on.last_error()
    assert "status 2, INVALID_ARGUMENT" in str(e)
    on.check(on.Status.OK, "nothing")  # OK raises nothing
    again = pickle.loads(pickle.dumps(e))
    assert type(again) is type(e) and again.message == e.message and again.status == e.status


def test_unknown_status_codes_still_raise():
    with pytest.raises(on.OceanNavError) as caught:
        on.check(77, "ocean_nav_future_function")
    assert caught.value.status == 77 and "unknown" in str(caught.value)


def test_null_pointer_status_from_a_raw_call():
    status = N.lib.ocean_nav_glider_params_default(None)
    assert status == on.Status.NULL_POINTER
    with pytest.raises(on.NullPointerError, match="must not be NULL"):
        on.check(status, "ocean_nav_glider_params_default")


def test_last_error_sizes_its_buffer_and_reports_small_ones():
    with pytest.raises(on.OceanNavError):
        on.analytic_options(42)
    message = on.last_error()
    needed = ctypes.c_size_t(0)
    assert N.lib.ocean_nav_last_error(None, 0, ctypes.byref(needed)) == on.Status.BUFFER_TOO_SMALL
    assert needed.value == len(message.encode()) + 1
    small = ctypes.create_string_buffer(4)
    assert N.lib.ocean_nav_last_error(small, 4, ctypes.byref(needed)) == on.Status.BUFFER_TOO_SMALL
    assert small.raw == b"\0" * 4, "nothing is written into a buffer that is too small"
    assert N.lib.ocean_nav_last_error(None, 8, None) == on.Status.NULL_POINTER


def test_last_error_is_per_thread():
    with pytest.raises(on.OceanNavError):
        on.analytic_options(42)
    here = on.last_error()
    seen = []

    def other():
        with pytest.raises(on.OceanNavError):
            on.analytic_options(43)
        seen.append(on.last_error())

    t = threading.Thread(target=other)
    t.start()
    t.join()
    assert "43" in seen[0] and "42" in here and on.last_error() == here


def test_library_location_order(monkeypatch, tmp_path):
    names = [str(p) for p in N.candidate_paths()]
    assert names[0].endswith("ocean_nav/libocean_nav.so") and names[-1].endswith("target/release/libocean_nav.so")
    monkeypatch.setenv("CARGO_TARGET_DIR", str(tmp_path))
    assert str(tmp_path / "release" / "libocean_nav.so") in map(str, N.candidate_paths())
    monkeypatch.setenv("OCEAN_NAV_LIB", str(tmp_path / "nothing.so"))
    with pytest.raises(N.LibraryNotFound, match="OCEAN_NAV_LIB"):
        N._load()
    monkeypatch.setenv("OCEAN_NAV_LIB", str(on.library_path))
    cdll, path = N._load()
    assert path == str(on.library_path)
