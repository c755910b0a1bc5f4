"""The batched calls (sampling, lon/lat <-> x/y, glider steps over arrays) against the
per-point calls, bit for bit, and their error cases: NULL, NaN, length 0, huge length."""

from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest
from data_paths import ocean_data

import ocean_nav as on
from ocean_nav import _native as N
from ocean_nav._native import lib

DP = ctypes.POINTER(ctypes.c_double)


@pytest.fixture(scope="module")
def wcofs():
    with on.Field.load_netcdf(ocean_data("WCOFS_subset.nc")) as field:
        yield field


@pytest.fixture(scope="module")
def vortex():
    with on.Field.analytic("vortex", obstacles=[on.circle(3800, 1200, 250)]) as field:
        yield field


def test_sample_batch_equals_the_per_point_call(vortex):
    rng = np.random.default_rng(3)
    x, y, t = rng.uniform(-500, 5500, 400), rng.uniform(-500, 5500, 400), rng.uniform(0, 7200, 400)
    s = vortex.sample(x, y, t)
    media = set()
    for k in range(x.size):
        one = vortex.sample_point(x[k], y[k], t[k])
        media.add(one.medium)
        assert s.medium[k] == one.medium
        assert s.velocity_mps[k].tolist() == [one.u_mps, one.v_mps]
        assert s.jacobian_per_s[k].tolist() == [[one.du_dx_per_s, one.du_dy_per_s], [one.dv_dx_per_s, one.dv_dy_per_s]]
    assert {on.Medium.WATER, on.Medium.LAND, on.Medium.OUTSIDE_DOMAIN} <= media


def test_conversion_batches_equal_the_per_point_calls(wcofs):
    i = wcofs.info()
    rng = np.random.default_rng(4)
    lon = rng.uniform(i.lon_min_deg, i.lon_max_deg, 200)
    lat = rng.uniform(i.lat_min_deg, i.lat_max_deg, 200)
    x, y = wcofs.lonlat_to_xy(lon, lat)
    lon2, lat2 = wcofs.xy_to_lonlat(x, y)
    for k in range(lon.size):
        assert (x[k], y[k]) == wcofs.lonlat_to_xy_point(lon[k], lat[k])
        assert (lon2[k], lat2[k]) == wcofs.xy_to_lonlat_point(x[k], y[k])
    np.testing.assert_allclose(lon2, lon, atol=1e-9)
    np.testing.assert_allclose(lat2, lat, atol=1e-9)


def test_unplaceable_points_raise_or_become_nan_with_a_status_per_point(wcofs):
    i = wcofs.info()
    lon = np.array([i.reference_lon_deg, i.reference_lon_deg + 120.0, i.reference_lon_deg - 0.5])
    lat = np.array([i.reference_lat_deg, 45.0, i.reference_lat_deg])
    with pytest.raises(on.OutsideDomainError, match="1 of 3 points"):
        wcofs.lonlat_to_xy(lon, lat)
    x, y = wcofs.lonlat_to_xy(lon, lat, outside="nan")
    assert np.isnan(x[1]) and np.isnan(y[1]) and np.isfinite(x[[0, 2]]).all()
    with pytest.raises(ValueError, match="outside"):
        wcofs.lonlat_to_xy(lon, lat, outside="ignore")
    # The raw call: per-point status, every output written.
    xs, ys, st = np.empty(3), np.empty(3), np.full(3, -1, dtype=np.int32)
    status = lib.ocean_nav_field_lonlat_to_xy_batch(
        wcofs.pointer, lon.ctypes.data_as(DP), lat.ctypes.data_as(DP), 3, xs.ctypes.data_as(DP), ys.ctypes.data_as(DP),
        st.ctypes.data_as(ctypes.POINTER(ctypes.c_int32)),
    )  # fmt: skip
    assert status == on.Status.OUTSIDE_DOMAIN
    assert st.tolist() == [on.Status.OK, on.Status.OUTSIDE_DOMAIN, on.Status.OK]
    assert xs[0] == x[0] and xs[2] == x[2]


def test_glider_step_batch_equals_the_per_point_step(vortex):
    rng = np.random.default_rng(5)
    n = 50
    states = np.column_stack((rng.uniform(0, 5000, n), rng.uniform(0, 5000, n), rng.uniform(-3, 3, n)))
    rates = rng.uniform(-0.05, 0.05, n)  # some beyond the 0.02 rad/s limit: saturated
    times = rng.uniform(0, 3600, n)
    steps = on.step_batch(vortex, states, rates, times, 20.0)
    assert steps.state.shape == (n, 3) and steps.jacobian_state.shape == (n, 3, 3) and steps.jacobian_control.shape == (n, 3)
    for k in range(n):
        one = on.step(vortex, states[k], rates[k], times[k], 20.0)
        assert np.array_equal(one.state, steps.state[k])
        assert np.array_equal(one.jacobian_state, steps.jacobian_state[k])
        assert np.array_equal(one.jacobian_control, steps.jacobian_control[k])
        assert one.medium == steps.medium[k]
    assert (steps.jacobian_control[np.abs(rates) > 0.02] == 0).all()
    # A scalar time and turn rate broadcast.
    same = on.step_batch(vortex, states, 0.01, 100.0, 20.0)
    assert np.array_equal(same.state[7], on.step(vortex, states[7], 0.01, 100.0, 20.0).state)


def test_length_zero_is_a_no_op(vortex, wcofs):
    s = vortex.sample(np.empty(0), np.empty(0), 0.0)
    assert s.medium.shape == (0,) and s.velocity_mps.shape == (0, 2) and s.jacobian_per_s.shape == (0, 2, 2)
    x, y = wcofs.lonlat_to_xy(np.empty(0), np.empty(0))
    assert x.shape == (0,) and y.shape == (0,)
    assert on.step_batch(vortex, np.empty((0, 3)), 0.0, 0.0, 20.0).state.shape == (0, 3)
    assert lib.ocean_nav_field_sample_batch(vortex.pointer, None, None, None, 0, None) == on.Status.OK
    assert lib.ocean_nav_field_xy_to_lonlat_batch(wcofs.pointer, None, None, 0, None, None, None) == on.Status.OK
    assert lib.ocean_nav_glider_step_batch(vortex.pointer, ctypes.byref(on.glider_params()), None, None, None, 0, 20.0, None, None, None, None) == on.Status.OK


def test_nan_null_and_huge_lengths_are_refused(vortex, wcofs):
    x = np.array([100.0, math.nan, 300.0])
    with pytest.raises(on.InvalidArgumentError, match=r"x_m\[1\]"):
        vortex.sample(x, 100.0, 0.0)
    with pytest.raises(on.InvalidArgumentError, match=r"lat_deg\[2\]"):
        wcofs.lonlat_to_xy([-124.0, -124.1, -124.2], [44.0, 44.1, math.inf])
    with pytest.raises(on.InvalidArgumentError, match=r"states\[1\].heading_rad"):
        on.step_batch(vortex, [[100, 100, 0], [200, 200, math.nan]], 0.0, 0.0, 20.0)
    with pytest.raises(on.InvalidArgumentError, match="dt_s"):
        on.step_batch(vortex, [[100, 100, 0]], 0.0, 0.0, -1.0)
    with pytest.raises(on.InvalidArgumentError, match="geographic"):
        vortex.lonlat_to_xy([0.0], [0.0])
    out = (N.OceanNavCurrentSample * 3)()
    ones = np.ones(3)
    assert lib.ocean_nav_field_sample_batch(vortex.pointer, None, ones.ctypes.data_as(DP), ones.ctypes.data_as(DP), 3, out) == on.Status.NULL_POINTER
    assert lib.ocean_nav_field_sample_batch(vortex.pointer, ones.ctypes.data_as(DP), ones.ctypes.data_as(DP), ones.ctypes.data_as(DP), 3, None) == on.Status.NULL_POINTER
    assert lib.ocean_nav_field_sample_batch(None, ones.ctypes.data_as(DP), ones.ctypes.data_as(DP), ones.ctypes.data_as(DP), 3, out) == on.Status.NULL_POINTER
    huge = 2**64 - 1
    assert lib.ocean_nav_field_sample_batch(vortex.pointer, ones.ctypes.data_as(DP), ones.ctypes.data_as(DP), ones.ctypes.data_as(DP), huge, out) == on.Status.INVALID_ARGUMENT
    assert "OCEAN_NAV_BATCH_MAX_COUNT" in on.last_error()
    o = np.empty(3)
    assert lib.ocean_nav_field_lonlat_to_xy_batch(wcofs.pointer, ones.ctypes.data_as(DP), ones.ctypes.data_as(DP), N.BATCH_MAX_COUNT + 1, o.ctypes.data_as(DP), o.ctypes.data_as(DP), None) == on.Status.INVALID_ARGUMENT
    nxt = (N.OceanNavState * 1)()
    st = (N.OceanNavState * 1)()
    assert lib.ocean_nav_glider_step_batch(vortex.pointer, ctypes.byref(on.glider_params()), st, ones.ctypes.data_as(DP), ones.ctypes.data_as(DP), huge, 20.0, nxt, None, None, None) == on.Status.INVALID_ARGUMENT
    assert lib.ocean_nav_glider_step_batch(vortex.pointer, None, st, ones.ctypes.data_as(DP), ones.ctypes.data_as(DP), 1, 20.0, nxt, None, None, None) == on.Status.NULL_POINTER
