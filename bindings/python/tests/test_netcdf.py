"""Fields loaded from real ocean-model NetCDF files through the binding: options, field info,
lon/lat <-> x/y, sampling, and every documented error."""

from __future__ import annotations

import math

import numpy as np
import pytest
from data_paths import ocean_data

import ocean_nav as on


@pytest.fixture(scope="module")
def wcofs():
    with on.Field.load_netcdf(ocean_data("WCOFS_subset.nc")) as field:
        yield field


def test_default_netcdf_options():
    o = on.netcdf_options()
    assert (o.convention, o.vertical, o.time_outside, o.cell_size_m) == (on.NetcdfConvention.AUTO, on.Vertical.SURFACE, on.TimeOutside.STRICT, 0.0)
    assert all(math.isnan(v) for v in (o.t_start_unix_s, o.t_end_unix_s, o.south_deg, o.north_deg, o.west_deg, o.east_deg))
    assert o.u_variable == b"" and on.netcdf_options(u_variable="u_sur").u_variable == b"u_sur"
    base = on.netcdf_options(cell_size_m=5000.0)
    assert on.netcdf_options(base, level=2).cell_size_m == 5000.0
    with pytest.raises(ValueError, match="longer"):
        on.netcdf_options(u_variable="x" * 64)
    with pytest.raises(TypeError):
        on.netcdf_options(u_var="u")


def test_roms_file_info(wcofs):
    i = wcofs.info()
    # The rho grid with its outer ring (which bounds the model cells of the points inside it).
    assert i.is_geographic == 1 and i.time_steps == 4 and (i.nx, i.ny) == (54, 75)
    assert i.start_unix_s == 1729126800.0  # 2024-10-17 01:00 UTC
    assert (i.t_min_s, i.t_max_s) == (0.0, 3 * 3600.0)
    assert 43.5 <= i.lat_min_deg < i.lat_max_deg <= 46.1 and -125.8 <= i.lon_min_deg < i.lon_max_deg <= -123.1
    assert i.x_min_m < 0.0 < i.x_max_m and i.y_min_m < 0.0 < i.y_max_m


def test_lonlat_round_trip_and_reference_point(wcofs):
    i = wcofs.info()
    x, y = wcofs.lonlat_to_xy(i.reference_lon_deg, i.reference_lat_deg)
    assert abs(x) < 1e-6 and abs(y) < 1e-6
    lon = np.linspace(-125.5, -123.5, 5)
    lat = np.array([[43.8], [45.9]])
    x, y = wcofs.lonlat_to_xy(lon, lat)
    assert x.shape == (2, 5) and np.all(np.diff(x, axis=1) > 0) and np.all(y[1] > y[0])
    lon2, lat2 = wcofs.xy_to_lonlat(x, y)
    np.testing.assert_allclose(lon2, np.broadcast_to(lon, (2, 5)), atol=1e-9)
    np.testing.assert_allclose(lat2, np.broadcast_to(lat, (2, 5)), atol=1e-9)
    with pytest.raises(on.OutsideDomainError):
        wcofs.lonlat_to_xy(i.reference_lon_deg + 120.0, 45.0)
    with pytest.raises(on.InvalidArgumentError):
        wcofs.xy_to_lonlat(math.nan, 0.0)


def test_samples_water_land_and_outside(wcofs):
    i = wcofs.info()
    xs = np.linspace(i.x_min_m + 1.0, i.x_max_m - 1.0, 41)
    s = wcofs.sample(xs, 0.0, 3600.0)
    assert np.any(s.medium == on.Medium.WATER) and np.any(s.medium == on.Medium.LAND), "the Oregon coast is in the box"
    speed = np.hypot(*s.velocity_mps[s.in_water].T)
    assert np.all(np.isfinite(speed)) and 0.0 < speed.max() < 3.0
    assert wcofs.sample(i.x_max_m + 1000.0, 0.0, 0.0).medium == on.Medium.OUTSIDE_DOMAIN
    assert wcofs.sample(0.0, 0.0, i.t_max_s + 60.0).medium == on.Medium.OUTSIDE_TIME


def test_options_select_box_time_and_resolution():
    path = ocean_data("WCOFS_subset.nc")
    with on.Field.load_netcdf(path, south_deg=44.0, north_deg=45.0, west_deg=-125.0, east_deg=-124.0, cell_size_m=2000.0) as f:
        i = f.info()
        assert i.cell_size_m == 2000.0 and i.lat_min_deg >= 43.95 and i.lat_max_deg <= 45.05
    with on.Field.load_netcdf(path, t_start_unix_s=1729126800.0 + 3600.0, t_end_unix_s=1729126800.0 + 7200.0) as f:
        assert f.info().time_steps == 2
    with on.Field.load_netcdf(path, time_outside=on.TimeOutside.HOLD_ENDS) as f:
        assert math.isinf(f.info().t_max_s)


def test_regular_cf_product_loads_in_a_box():
    path = ocean_data("cmems_glo_cur_2024-01_1deg_5day.nc")
    box = dict(south_deg=30.0, north_deg=42.0, west_deg=-75.0, east_deg=-60.0)  # the Gulf Stream
    with on.Field.load_netcdf(path, convention=on.NetcdfConvention.CF_REGULAR, **box) as f:
        i = f.info()
        assert i.time_steps == 6 and i.is_geographic == 1
        assert 29.0 <= i.lat_min_deg and i.lat_max_deg <= 43.0
        s = f.sample(np.linspace(i.x_min_m, i.x_max_m, 9) * 0.9, 0.0, 0.0)
        assert np.any(np.hypot(*s.velocity_mps[s.in_water].T) > 0.1)
    with pytest.raises(on.UnsupportedError, match="bounding box"):
        on.Field.load_netcdf(path)  # the whole globe does not fit one local plane


def test_load_errors(tmp_path):
    path = ocean_data("WCOFS_subset.nc")
    with pytest.raises(on.OceanNavFileNotFoundError, match="absent.nc"):
        on.Field.load_netcdf(tmp_path / "absent.nc")
    garbage = tmp_path / "garbage.nc"
    garbage.write_bytes(b"this is not a NetCDF file\n" * 20)
    with pytest.raises(on.MalformedFileError) as caught:
        on.Field.load_netcdf(garbage)
    assert caught.value.status is on.Status.MALFORMED_FILE and "garbage.nc" in caught.value.message
    with pytest.raises(on.MissingVariableError):
        on.Field.load_netcdf(path, u_variable="no_such_variable", v_variable="v_sur")
    with pytest.raises(on.EmptySelectionError):
        on.Field.load_netcdf(path, t_start_unix_s=0.0, t_end_unix_s=1000.0)
    with pytest.raises(on.InvalidArgumentError):
        on.Field.load_netcdf(path, convention=9)


def test_analytic_field_info_and_no_geography():
    with on.Field.analytic("meander") as f:
        i = f.info()
        assert (i.x_min_m, i.x_max_m, i.y_min_m, i.y_max_m, i.cell_size_m) == (0.0, 5000.0, 0.0, 5000.0, 100.0)
        assert i.is_geographic == 0 and i.time_steps == 0 and math.isinf(i.t_max_s) and math.isnan(i.reference_lat_deg)
        with pytest.raises(on.InvalidArgumentError, match="geographic"):
            f.lonlat_to_xy(0.0, 0.0)
        with pytest.raises(on.InvalidArgumentError):
            f.xy_to_lonlat(0.0, 0.0)


def test_environment_over_a_loaded_field(wcofs):
    from ocean_nav.env import OceanNavEnv

    env = OceanNavEnv(wcofs, min_start_goal_distance_m=5000.0, margin_m=5000.0)
    observation, info = env.reset(seed=3)
    i = wcofs.info()
    assert i.x_min_m <= info["state"][0] <= i.x_max_m and env.observation_space.contains(observation)
    assert wcofs.sample(*info["state"][:2], 0.0).medium == on.Medium.WATER
    for _ in range(5):
        observation, reward, terminated, truncated, info = env.step([0.0])
    assert info["steps"] == 5 and np.isfinite(reward)
    env.close()
    assert not wcofs.closed


def test_croco_options_and_relative_time_flag(wcofs, tmp_path):
    o = on.netcdf_options(grid_file=tmp_path / "croco_grd.nc", time_reference_unix_s=1.7e9)
    assert o.grid_file == str(tmp_path / "croco_grd.nc").encode() and o.time_reference_unix_s == 1.7e9
    assert math.isnan(on.netcdf_options().time_reference_unix_s) and on.netcdf_options().grid_file == b""
    with pytest.raises(ValueError, match="longer"):
        on.netcdf_options(grid_file="x" * 1024)
    # WCOFS times have a reference date: they are real, not relative.
    assert wcofs.info().times_are_relative == 0
    # A grid file that does not exist is named in the error.
    with pytest.raises(on.OceanNavError, match="no_grd.nc"):
        on.Field.load_netcdf(ocean_data("WCOFS_subset.nc"), grid_file=str(tmp_path / "no_grd.nc"))


def _z_level_file(path):
    """A regular lat/lon product with levels at 0, 20 and 100 m: uo = 0.5 - 0.002 depth,
    vo = 0.1 + 0.001 depth (m/s), one step; NaN below 20 m in the first column (a shelf)."""
    import xarray as xr

    depth = np.array([0.0, 20.0, 100.0])
    lat, lon = np.linspace(40.0, 41.0, 11), np.linspace(-70.0, -69.0, 11)
    uo = np.broadcast_to((0.5 - 0.002 * depth)[None, :, None, None], (1, 3, 11, 11)).copy()
    vo = np.broadcast_to((0.1 + 0.001 * depth)[None, :, None, None], (1, 3, 11, 11)).copy()
    uo[:, 2, :, 0] = vo[:, 2, :, 0] = np.nan
    ds = xr.Dataset(
        {"uo": (("time", "depth", "latitude", "longitude"), uo), "vo": (("time", "depth", "latitude", "longitude"), vo)},
        coords={
            "time": ("time", [0.0], {"units": "hours since 2024-01-01"}),
            "depth": ("depth", depth, {"positive": "down", "units": "m"}),
            "latitude": ("latitude", lat, {"units": "degrees_north"}),
            "longitude": ("longitude", lon, {"units": "degrees_east"}),
        },
    )
    ds.to_netcdf(path)


def test_depth_and_depth_band_options(tmp_path):
    path = tmp_path / "zlevels.nc"
    _z_level_file(path)
    o = on.netcdf_options(depth_top_m=0.0, depth_bottom_m=100.0, band_coverage="water_column")
    assert (o.vertical, o.band_coverage) == (on.Vertical.DEPTH_BAND, on.BandCoverage.WATER_COLUMN)
    assert on.netcdf_options(depth_m=10.0).vertical == on.Vertical.DEPTH
    assert math.isnan(on.netcdf_options().depth_m) and on.netcdf_options().band_coverage == on.BandCoverage.STRICT

    def current(field, lon):
        x, y = field.lonlat_to_xy(lon, 40.5)
        s = field.sample(np.atleast_1d(x), np.atleast_1d(y), 0.0)
        return s.medium[0], s.velocity_mps[0]

    with on.Field.load_netcdf(path, depth_m=10.0) as f:
        i = f.info()
        medium, uv = current(f, 0.5 * (i.lon_min_deg + i.lon_max_deg))
        assert medium == on.Medium.WATER and np.allclose(uv, [0.48, 0.11], atol=1e-6)
    # 0-100 m: the mean of the linear profile is its value at 50 m.
    with on.Field.load_netcdf(path, depth_top_m=0.0, depth_bottom_m=100.0) as f:
        i = f.info()
        medium, uv = current(f, 0.5 * (i.lon_min_deg + i.lon_max_deg))
        assert medium == on.Medium.WATER and np.allclose(uv, [0.4, 0.15], atol=1e-6)
    # The shelf column (data to 20 m) is land below 20 m.
    with on.Field.load_netcdf(path, depth_m=60.0) as f:
        assert current(f, -70.0)[0] == on.Medium.LAND
    with pytest.raises(on.InvalidArgumentError, match="below the data"):
        on.Field.load_netcdf(path, depth_top_m=150.0, depth_bottom_m=200.0)
    with pytest.raises(on.InvalidArgumentError, match="shallower than the bottom"):
        on.Field.load_netcdf(path, depth_top_m=50.0, depth_bottom_m=10.0)
    with pytest.raises(on.InvalidArgumentError):
        on.Field.load_netcdf(path, depth_m=math.nan)
    with pytest.raises(on.InvalidArgumentError, match="no vertical dimension"):
        on.Field.load_netcdf(ocean_data("cmems_glo_cur_2024-01_1deg_5day.nc"), depth_m=10.0)
