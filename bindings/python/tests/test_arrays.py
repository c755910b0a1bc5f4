"""Fields from your own arrays (``ocean_nav_field_new_from_arrays``, ``Field.from_arrays``,
``Field.from_xarray``): a real file's arrays give the field the library loads from that file,
and bad arrays are refused."""

from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest
from data_paths import ocean_data

import ocean_nav as on

BOX = dict(south_deg=25.0, north_deg=45.0, west_deg=-80.0, east_deg=-55.0)


@pytest.fixture(scope="module")
def cmems():
    xr = pytest.importorskip("xarray")
    path = ocean_data("cmems_glo_cur_2024-01_1deg_5day.nc")
    with xr.open_dataset(path) as ds:
        # The loader keeps the points in the box plus one on each side: the same slice.
        lat, lon = ds["latitude"].values, ds["longitude"].values
        j = np.flatnonzero((lat >= BOX["south_deg"]) & (lat <= BOX["north_deg"]))
        i = np.flatnonzero((lon >= BOX["west_deg"]) & (lon <= BOX["east_deg"]))
        sub = ds.isel(latitude=slice(j[0] - 1, j[-1] + 2), longitude=slice(i[0] - 1, i[-1] + 2)).load()
    with on.Field.load_netcdf(path, **BOX) as loaded:
        yield path, sub, loaded


def points(info, n, seed):
    rng = np.random.default_rng(seed)
    return (rng.uniform(info.x_min_m, info.x_max_m, n), rng.uniform(info.y_min_m, info.y_max_m, n), rng.uniform(info.t_min_s, info.t_max_s, n))


def test_a_real_files_arrays_give_the_loaded_field(cmems):
    _, ds, loaded = cmems
    li = loaded.info()
    # Same grid options as the load: its reference point (the box's centre) and resolution.
    with on.Field.from_xarray(ds, reference_lat_deg=li.reference_lat_deg, reference_lon_deg=li.reference_lon_deg, cell_size_m=li.cell_size_m) as field:
        fi = field.info()
        assert (fi.is_geographic, fi.time_steps, fi.start_unix_s, fi.cell_size_m) == (1, li.time_steps, li.start_unix_s, li.cell_size_m)
        assert (fi.reference_lat_deg, fi.reference_lon_deg, fi.t_max_s) == (li.reference_lat_deg, li.reference_lon_deg, li.t_max_s)
        # The loader clips its grid to the box; nodes lie on one lattice, so the loaded extent
        # is inside this one and every point of it samples the same nodes.
        assert fi.x_min_m <= li.x_min_m and fi.x_max_m >= li.x_max_m and fi.y_min_m <= li.y_min_m and fi.y_max_m >= li.y_max_m
        # Over the whole loaded extent, its edge included (the loader regrids beyond its box
        # and cuts, so the coast fill at the edge sees the same neighbours), and at the nodes
        # of its edge rows and columns.
        x, y, t = points(li, 5000, 1)
        h = li.cell_size_m
        ex = np.concatenate((np.arange(li.x_min_m, li.x_max_m + h / 2, h), np.full(li.ny, li.x_min_m), np.full(li.ny, li.x_max_m)))
        ey = np.concatenate((np.full(li.nx, li.y_min_m), np.linspace(li.y_min_m, li.y_max_m, li.ny), np.linspace(li.y_min_m, li.y_max_m, li.ny)))
        ex = np.concatenate((ex, np.arange(li.x_min_m, li.x_max_m + h / 2, h)))
        ey = np.concatenate((ey, np.full(li.nx, li.y_max_m)))
        # 1 mm inside: the far edges themselves are outside the loaded grid (half-open cells).
        ex, ey = np.clip(ex, li.x_min_m + 1e-3, li.x_max_m - 1e-3), np.clip(ey, li.y_min_m + 1e-3, li.y_max_m - 1e-3)
        x, y, t = np.concatenate((x, ex)), np.concatenate((y, ey)), np.concatenate((t, np.full(ex.size, 0.5 * li.t_max_s)))
        a, b = loaded.sample(x, y, t), field.sample(x, y, t)
        assert np.array_equal(a.medium, b.medium)
        assert {int(m) for m in np.unique(a.medium)} >= {on.Medium.WATER, on.Medium.LAND}
        # The same node values; node positions are x0 + i·h from two different x0, so the
        # interpolation weights agree to rounding (1e-15 m/s), not bit for bit.
        np.testing.assert_allclose(b.velocity_mps, a.velocity_mps, rtol=0, atol=1e-12)
        np.testing.assert_allclose(b.jacobian_per_s, a.jacobian_per_s, rtol=0, atol=1e-15)
        assert np.abs(a.velocity_mps).max() > 0.5
        lon, lat = np.array([-70.0, -60.5]), np.array([30.0, 40.25])
        assert np.array_equal(np.array(loaded.lonlat_to_xy(lon, lat)), np.array(field.lonlat_to_xy(lon, lat)))
        assert field.sample(x[0], y[0], li.t_max_s + 1.0).medium == on.Medium.OUTSIDE_TIME


def test_native_resolution_and_plain_arrays_match_too(cmems):
    path, ds, loaded = cmems
    li = loaded.info()
    u = ds["uo"].values
    # netCDF4's masked arrays (fill -> mask) are accepted as they come.
    netCDF4 = pytest.importorskip("netCDF4")
    with netCDF4.Dataset(path) as nc:
        lat_all, lon_all = nc["latitude"][:], nc["longitude"][:]
        j0 = int(np.searchsorted(lat_all, ds["latitude"].values[0]))
        i0 = int(np.searchsorted(lon_all, ds["longitude"].values[0]))
        nj, ni = ds.sizes["latitude"], ds.sizes["longitude"]
        uo = nc["uo"][:, j0 : j0 + nj, i0 : i0 + ni]
        vo = nc["vo"][:, j0 : j0 + nj, i0 : i0 + ni]
        assert isinstance(uo, np.ma.MaskedArray)
        np.testing.assert_array_equal(np.ma.filled(uo, np.nan), u)
        time = ds["time"].values
        lon, lat = lon_all[i0 : i0 + ni], lat_all[j0 : j0 + nj]
    with on.Field.from_arrays(uo, vo, time=time, lon=lon, lat=lat, reference_lat_deg=li.reference_lat_deg, reference_lon_deg=li.reference_lon_deg) as field:
        # The native resolution is computed from the same points: the same as the load's.
        assert field.info().cell_size_m == li.cell_size_m
        # Everywhere in the loaded extent (see the test above).
        x, y, t = points(li, 2000, 2)
        assert np.array_equal(field.sample(x, y, t).medium, loaded.sample(x, y, t).medium)
        np.testing.assert_allclose(field.sample(x, y, t).velocity_mps, loaded.sample(x, y, t).velocity_mps, rtol=0, atol=1e-12)
    # A water mask makes land where the data have water.
    mask = np.ones((nj, ni), dtype=bool)
    mask[:, : ni // 2] = False
    with on.Field.from_arrays(uo, vo, time=time, lon=lon, lat=lat, water_mask=mask) as masked:
        mx, my = masked.lonlat_to_xy(lon[2], lat[nj // 2])
        assert masked.sample(mx, my, 0.0).medium == on.Medium.LAND


def test_an_xy_grid_with_a_reference_is_geographic():
    x = np.arange(5) * 1000.0 - 2000.0
    y = np.arange(4) * 1000.0
    u = np.full((2, 4, 5), 0.3)
    v = np.full((2, 4, 5), -0.1)
    u[:, 1, 1] = np.nan
    t = np.array(["2024-01-01T00:00", "2024-01-01T06:00"], dtype="datetime64[s]")
    with on.Field.from_arrays(u, v, time=t, x=x, y=y) as plane:
        i = plane.info()
        assert (i.is_geographic, i.nx, i.ny, i.time_steps, i.start_unix_s, i.t_max_s) == (0, 5, 4, 2, 1704067200.0, 21600.0)
        s = plane.sample([500.0, -1500.0, -2500.0], [2500.0, 1500.0, 500.0], 3600.0)
        assert s.medium.tolist() == [on.Medium.WATER, on.Medium.LAND, on.Medium.OUTSIDE_DOMAIN]
        np.testing.assert_allclose(s.velocity_mps[0], [0.3, -0.1], rtol=1e-7)
        with pytest.raises(on.InvalidArgumentError, match="geographic"):
            plane.lonlat_to_xy(0.0, 0.0)
    with on.Field.from_arrays(u[0], v[0], time=1.7e9, x=x, y=y, reference_lat_deg=36.0, reference_lon_deg=-122.0) as geo:
        assert geo.info().is_geographic == 1 and geo.info().time_steps == 1
        gx, gy = geo.lonlat_to_xy(-122.0, 36.0)
        assert abs(gx) < 1e-6 and abs(gy) < 1e-6


def test_bad_arrays_are_refused():
    lon, lat = np.linspace(-70, -68, 9), np.linspace(30, 32, 9)
    u = np.zeros((1, 9, 9))
    ok = dict(time=[1.7e9], lon=lon, lat=lat)
    with pytest.raises(ValueError, match="expected"):
        on.Field.from_arrays(u[:, :8], u[:, :8], **ok)
    with pytest.raises(TypeError, match="lon= and lat="):
        on.Field.from_arrays(u, u, time=[1.7e9], lon=lon, y=lat)
    with pytest.raises(on.InvalidArgumentError, match="increasing"):
        on.Field.from_arrays(u, u, time=[1.7e9], lon=lon[::-1], lat=lat)
    with pytest.raises(on.InvalidArgumentError, match="finite"):
        on.Field.from_arrays(u, u, time=[1.7e9], lon=np.where(lon == lon[3], np.nan, lon), lat=lat)
    with pytest.raises(on.InvalidArgumentError, match="90"):
        on.Field.from_arrays(u, u, time=[1.7e9], lon=lon, lat=lat + 60.0)
    with pytest.raises(on.InvalidArgumentError, match="increasing"):
        on.Field.from_arrays(np.zeros((2, 9, 9)), np.zeros((2, 9, 9)), time=[1.7e9, 1.7e9], lon=lon, lat=lat)
    with pytest.raises(on.EmptySelectionError, match="land"):
        on.Field.from_arrays(u + np.nan, u, **ok)
    with pytest.raises(on.InvalidArgumentError, match="infinite"):
        on.Field.from_arrays(u + np.inf, u, **ok)
    with pytest.raises(on.UnsupportedError, match="evenly"):
        on.Field.from_arrays(u, u, time=[1.7e9], x=np.arange(9.0) ** 2, y=np.arange(9.0))
    with pytest.raises(on.UnsupportedError, match="plane"):
        on.Field.from_arrays(np.zeros((1, 2, 200)), np.zeros((1, 2, 200)), time=[1.7e9], lon=np.linspace(-179, 179, 200), lat=[0.0, 1.0])
    with pytest.raises(ValueError):  # also an on.InvalidArgumentError
        on.Field.from_arrays(u, u, **ok, time_outside=7)
    # The raw call: lengths that do not fit, NULL arrays, sizes beyond the bound.
    options = on.ArrayFieldOptions()
    assert on.lib.ocean_nav_array_field_options_default(ctypes.byref(options)) == on.Status.OK
    assert options.grid == on.ArrayGrid.LON_LAT and math.isnan(options.reference_lat_deg) and options.cell_size_m == 0.0
    dp = ctypes.POINTER(ctypes.c_double)
    t = np.array([1.7e9])
    out = ctypes.POINTER(on._native.OceanNavField)()

    def call(nx=9, u_ptr=u.ctypes.data_as(dp), values=81, nt=1, mask=None, mask_len=0):
        return on.lib.ocean_nav_field_new_from_arrays(
            ctypes.byref(options), lon.ctypes.data_as(dp), nx, lat.ctypes.data_as(dp), 9, t.ctypes.data_as(dp), nt,
            u_ptr, u.ctypes.data_as(dp), values, mask, mask_len, ctypes.byref(out),
        )  # fmt: skip

    assert call(values=80) == on.Status.GRID_MISMATCH
    assert call(u_ptr=None) == on.Status.NULL_POINTER
    assert call(nt=2**62) == on.Status.INVALID_ARGUMENT
    assert call(values=2**64 - 1) == on.Status.INVALID_ARGUMENT
    mask = np.ones(80, dtype=np.uint8)
    assert call(mask=mask.ctypes.data_as(ctypes.POINTER(ctypes.c_uint8)), mask_len=80) == on.Status.GRID_MISMATCH
    assert not out
    assert call() == on.Status.OK and out
    on.Field(out).close()


def test_from_xarray_finds_cf_names():
    xr = pytest.importorskip("xarray")
    lon, lat = np.linspace(-70, -68, 9), np.linspace(30, 32, 9)
    t = np.array(["2024-01-01", "2024-01-02"], dtype="datetime64[ns]")
    u = np.full((2, 3, 9, 9), 0.2)
    u[:, 1] = 0.5  # not the surface
    ds = xr.Dataset(
        {
            "water_u": (("time", "depth", "lat", "lon"), u),
            "water_v": (("time", "depth", "lat", "lon"), np.zeros_like(u)),
        },
        coords={"time": t, "depth": [10.0, 0.0, 50.0], "lat": lat, "lon": lon},
    )
    with on.Field.from_xarray(ds) as f:
        x, y = f.lonlat_to_xy(-69.0, 31.0)
        assert abs(f.sample(x, y, 0.0).velocity_mps[0] - 0.5) < 1e-6, "the level nearest the surface"
    with on.Field.from_xarray(ds, level=0) as f:
        assert abs(f.sample(*f.lonlat_to_xy(-69.0, 31.0), 0.0).velocity_mps[0] - 0.2) < 1e-6
    # By standard_name, whatever the variable names; dimensions in another order.
    renamed = ds.rename({"water_u": "east", "water_v": "north"}).transpose("lon", "depth", "lat", "time")
    renamed["east"].attrs["standard_name"] = "eastward_sea_water_velocity"
    renamed["north"].attrs["standard_name"] = "northward_sea_water_velocity"
    with on.Field.from_xarray(renamed) as f:
        assert f.info().time_steps == 2 and f.info().is_geographic == 1
    with pytest.raises(KeyError, match="eastward velocity"):
        on.Field.from_xarray(ds.rename({"water_u": "speed"}))
    with pytest.raises(ValueError, match="unrecognised dimension"):
        on.Field.from_xarray(ds.rename({"depth": "member"}).drop_vars("member"))
