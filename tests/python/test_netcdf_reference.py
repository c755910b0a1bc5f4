"""Checks of the Python reference itself (tests/python/netcdf_reference.py), independent of Rust."""

import os
from pathlib import Path

import numpy as np
import pytest

import netcdf_reference as ref

ROOT = Path(__file__).resolve().parents[2]


def data(name):
    for d in (ROOT.parent / "shared" / "data" / "ocean", Path("/work/shared/data/ocean")):
        if (d / name).exists():
            return str(d / name)
    pytest.fail(f"{name} not found in ../shared/data/ocean nor /work/shared/data/ocean")


def test_closed_form_inverse_bilinear_recovers_parameters():
    rng = np.random.default_rng(1)
    a, b, c, d = (np.array(p, float) for p in [(0, 0), (10, 1), (12, 9), (-1, 8)])
    s, t = rng.random(50), rng.random(50)
    p = ((1 - s) * (1 - t))[:, None] * a + (s * (1 - t))[:, None] * b + (s * t)[:, None] * c + ((1 - s) * t)[:, None] * d
    n = len(p)
    s2, t2 = ref.inverse_bilinear(p, np.tile(a, (n, 1)), np.tile(b, (n, 1)), np.tile(c, (n, 1)), np.tile(d, (n, 1)))
    assert np.allclose(s2, s, atol=1e-10) and np.allclose(t2, t, atol=1e-10)
    far = np.array([[30.0, 30.0]])
    s3, _ = ref.inverse_bilinear(far, a[None], b[None], c[None], d[None])
    assert np.isnan(s3[0])


def test_convergence_matches_proj_factors():
    proj = ref.tmerc(44.8, -124.5)
    lon, lat = np.array([-123.0, -125.7, -124.5]), np.array([46.0, 43.5, 45.0])
    gamma = ref.convergence_rad(proj, lon, lat)
    factors = proj.get_factors(lon, lat)
    assert np.allclose(np.abs(gamma), np.abs(np.radians(factors.meridian_convergence)), atol=1e-9)
    # East of the reference meridian in the north, true north leans west in the plane.
    assert gamma[0] > 0 and gamma[1] < 0 and abs(gamma[2]) < 1e-12


def test_real_file_times_follow_their_units():
    wcofs = ref.roms_source(data("WCOFS_subset.nc"), None, None)
    assert wcofs["times"][0] == 1729126800.0  # 2024-10-17 01:00 UTC
    assert np.all(np.diff(wcofs["times"]) == 3600.0)
    area = dict(south_deg=25.0, north_deg=45.0, west_deg=-80.0, east_deg=-55.0)
    cmems = ref.cf_source(data("cmems_glo_cur_2024-01_1deg_5day.nc"), area, None)
    assert cmems["times"][0] == 1704240000.0  # 2024-01-03, from `units`, not `unit_long`
    assert np.all(np.diff(cmems["times"]) == 5 * 86400.0)
    # NaN in the file is land.
    assert (cmems["cls"] == ref.LAND).sum() > 20


def test_stretching_curves_3_and_5_run_from_the_bottom_to_the_surface():
    s = np.linspace(-1, 0, 41)
    for vs, ts, tb in [(3, 0.65, 1.0), (3, 1.0, 3.0), (5, 6.0, 2.0)]:
        c = ref.stretching(vs, ts, tb, s)
        assert abs(c[0] + 1) < 1e-12 and abs(c[-1]) < 1e-12 and np.all(np.diff(c) > 0), (vs, c)
    # Geyer's blend is even at s = -1/2: the mean of its bottom and surface curves there.
    lc = np.log(np.cosh(3.0))
    half = 0.5 * ((np.log(np.cosh(3.0 * 0.5)) / lc - 1) - np.log(np.cosh(3.0 * 0.5**0.65)) / lc)
    assert abs(ref.stretching(3, 0.65, 1.0, -0.5) - half) < 1e-15
    # Souza's s: inside (-1, 0), increasing, finer at the surface than at the bottom.
    q = ref.souza_s_rho(20)
    assert q[0] > -1 and q[-1] < 0 and np.all(np.diff(q) > 0) and q[-1] - q[-2] < q[1] - q[0]


def test_used_levels_bracket_the_depth_or_band():
    d = np.array([0.5, 10.0, 50.0, 100.0, 500.0])
    used = lambda a, b: list(np.nonzero(ref.used_levels(d, a, b))[0])
    assert used(60, 60) == [2, 3] and used(50, 50) == [2] and used(0.1, 0.1) == [0] and used(900, 900) == [4]
    assert used(0, 0.7) == [0, 1] and used(3, 200) == [0, 1, 2, 3, 4] and used(20, 80) == [1, 2, 3] and used(600, 700) == [4]
