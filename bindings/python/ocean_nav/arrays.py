"""Fields from your own arrays: numpy arrays (``ocean_nav_field_new_from_arrays``) or an
xarray dataset with CF names, as the file loader understands them."""

from __future__ import annotations

import ctypes
from typing import Any, Optional, Sequence

import numpy as np

from . import _native as N
from ._native import ArrayGrid, TimeOutside, lib
from ._util import enum_code
from .errors import check

ArrayFieldOptions = N.OceanNavArrayFieldOptions
ArrayFieldOptions.__doc__ = "``OceanNavArrayFieldOptions``: grid kind, resolution, reference and time policy of a field from arrays."

# The names the CF loader recognises (src/fields/netcdf/cf.rs), in its order of preference.
U_STANDARD_NAMES = ("eastward_sea_water_velocity", "surface_eastward_sea_water_velocity", "eastward_sea_water_velocity_assuming_no_tide")
V_STANDARD_NAMES = ("northward_sea_water_velocity", "surface_northward_sea_water_velocity", "northward_sea_water_velocity_assuming_no_tide")
U_NAMES = ("uo", "water_u", "u", "ucur", "uvel", "u_surf")
V_NAMES = ("vo", "water_v", "v", "vcur", "vvel", "v_surf")
_LAT_UNITS = {"degrees_north", "degree_north", "degree_n", "degrees_n", "degreen", "degreesn"}
_LON_UNITS = {"degrees_east", "degree_east", "degree_e", "degrees_e", "degreee", "degreese"}
_VERTICAL_STANDARD = {"depth", "height", "altitude", "depth_below_geoid", "sea_floor_depth_below_sea_surface"}


def unix_seconds(time) -> np.ndarray:
    """Times as float Unix seconds: ``numpy.datetime64`` values (any unit) or numbers that
    already are Unix seconds."""
    t = np.atleast_1d(np.asarray(time))
    if np.issubdtype(t.dtype, np.datetime64):
        ns = t.astype("datetime64[ns]").astype(np.int64)
        return ns // 1_000_000_000 + (ns % 1_000_000_000) / 1e9
    if t.dtype == object:
        raise TypeError("times must be numpy datetime64 or Unix seconds; cftime dates (non-standard calendars) are not supported")
    return t.astype(np.float64)


def _doubles(name: str, value) -> np.ndarray:
    if isinstance(value, np.ma.MaskedArray):
        value = value.astype(np.float64).filled(np.nan)
    a = np.ascontiguousarray(value, dtype=np.float64)
    return a


def from_arrays(
    u,
    v,
    *,
    time,
    lon=None,
    lat=None,
    x=None,
    y=None,
    water_mask=None,
    cell_size_m: float = 0.0,
    reference_lat_deg: Optional[float] = None,
    reference_lon_deg: Optional[float] = None,
    time_outside: Any = TimeOutside.STRICT,
):
    """A field from arrays (``ocean_nav_field_new_from_arrays``); see :meth:`Field.from_arrays`."""
    from .field import Field

    if (lon is None) != (lat is None) or (x is None) != (y is None) or (lon is None) == (x is None):
        raise TypeError("give either lon= and lat= (degrees) or x= and y= (metres)")
    grid = ArrayGrid.LON_LAT if lon is not None else ArrayGrid.XY
    cx = _doubles("lon" if lon is not None else "x", lon if lon is not None else x).reshape(-1)
    cy = _doubles("lat" if lat is not None else "y", lat if lat is not None else y).reshape(-1)
    times = np.ascontiguousarray(unix_seconds(time), dtype=np.float64).reshape(-1)
    u, v = _doubles("u", u), _doubles("v", v)
    if u.shape != v.shape:
        raise ValueError(f"u {u.shape} and v {v.shape} must have the same shape")
    if u.ndim == 2:
        u, v = u[np.newaxis], v[np.newaxis]
    expected = (times.size, cy.size, cx.size)
    if u.shape != expected:
        raise ValueError(f"u and v have shape {u.shape}; expected (time, y, x) = {expected}")
    mask = None
    if water_mask is not None:
        mask = np.ascontiguousarray(np.asarray(water_mask) != 0, dtype=np.uint8)
        if mask.shape != (cy.size, cx.size):
            raise ValueError(f"water_mask has shape {mask.shape}; expected (y, x) = {(cy.size, cx.size)}")
    options = ArrayFieldOptions()
    check(lib.ocean_nav_array_field_options_default(ctypes.byref(options)), "ocean_nav_array_field_options_default")
    options.grid = int(grid)
    options.time_outside = enum_code(TimeOutside, time_outside)
    options.cell_size_m = float(cell_size_m)
    if reference_lat_deg is not None:
        options.reference_lat_deg = float(reference_lat_deg)
    if reference_lon_deg is not None:
        options.reference_lon_deg = float(reference_lon_deg)
    dp = ctypes.POINTER(ctypes.c_double)
    mask_pointer = mask.ctypes.data_as(ctypes.POINTER(ctypes.c_uint8)) if mask is not None else None
    out = ctypes.POINTER(N.OceanNavField)()
    status = lib.ocean_nav_field_new_from_arrays(
        ctypes.byref(options),
        cx.ctypes.data_as(dp),
        cx.size,
        cy.ctypes.data_as(dp),
        cy.size,
        times.ctypes.data_as(dp),
        times.size,
        u.ctypes.data_as(dp),
        v.ctypes.data_as(dp),
        u.size,
        mask_pointer,
        0 if mask is None else mask.size,
        ctypes.byref(out),
    )
    check(status, "ocean_nav_field_new_from_arrays")
    return Field(out)


def _attr(da, name: str) -> str:
    value = da.attrs.get(name, "")
    return str(value).strip().lower() if value is not None else ""


def _velocity(ds, chosen: Optional[str], standard: Sequence[str], names: Sequence[str], what: str) -> str:
    if chosen is not None:
        if chosen not in ds.variables:
            raise KeyError(f"variable {chosen!r} (chosen as the {what} velocity) is not in the dataset")
        return chosen
    for name in ds.data_vars:
        if _attr(ds[name], "standard_name") in standard and ds[name].ndim >= 2:
            return str(name)
    for name in names:
        if name in ds.variables:
            return name
    raise KeyError(
        f"no {what} velocity: no variable named {list(names)} or with standard_name {list(standard)} (variables: {list(ds.variables)})"
    )


def _classify(ds, dim: str) -> str:
    """'lat', 'lon', 'time', 'z' or 'other', as the file loader classifies a dimension."""
    coord = ds[dim] if dim in ds.variables and ds[dim].dims == (dim,) else None
    text = (lambda a: _attr(coord, a)) if coord is not None else (lambda a: "")
    standard, units, axis = text("standard_name"), text("units"), text("axis")
    if standard == "latitude" or units in _LAT_UNITS:
        return "lat"
    if standard == "longitude" or units in _LON_UNITS:
        return "lon"
    if standard == "time" or axis == "t" or " since " in units or (coord is not None and np.issubdtype(coord.dtype, np.datetime64)):
        return "time"
    if axis == "z" or text("positive") or standard in _VERTICAL_STANDARD:
        return "z"
    return {
        "lat": "lat", "latitude": "lat", "nav_lat": "lat",
        "lon": "lon", "longitude": "lon", "nav_lon": "lon",
        "time": "time", "t": "time", "time_counter": "time", "ocean_time": "time",
        "depth": "z", "deptht": "z", "depthu": "z", "depthv": "z", "lev": "z", "level": "z", "z": "z", "elevation": "z",
    }.get(dim.lower(), "other")  # fmt: skip


def from_xarray(dataset, *, u: Optional[str] = None, v: Optional[str] = None, level: Optional[int] = None, **options):
    """A field from an xarray dataset; see :meth:`Field.from_xarray`."""
    u_name = _velocity(dataset, u, U_STANDARD_NAMES, U_NAMES, "eastward")
    v_name = _velocity(dataset, v, V_STANDARD_NAMES, V_NAMES, "northward")
    ua, va = dataset[u_name], dataset[v_name]
    if ua.dims != va.dims:
        raise ValueError(f"{u_name} {ua.dims} and {v_name} {va.dims} must share their dimensions")
    kinds = {d: _classify(dataset, d) for d in ua.dims}
    by_kind = {k: [d for d, x in kinds.items() if x == k] for k in ("lat", "lon", "time", "z", "other")}
    if len(by_kind["lat"]) != 1 or len(by_kind["lon"]) != 1:
        raise ValueError(f"{u_name} has dimensions {ua.dims}; one latitude and one longitude dimension are needed")
    if len(by_kind["time"]) > 1 or len(by_kind["z"]) > 1:
        raise ValueError(f"{u_name} has several time or vertical dimensions: {ua.dims}")
    select = {}
    for d in by_kind["other"]:
        if ua.sizes[d] != 1:
            raise ValueError(f"{u_name} has an unrecognised dimension {d!r} of length {ua.sizes[d]}")
        select[d] = 0
    if by_kind["z"]:
        zd = by_kind["z"][0]
        if level is None:
            if zd not in dataset.variables:
                raise ValueError(f"vertical dimension {zd!r} has no coordinate variable to find the surface; choose a level")
            depth = np.asarray(dataset[zd].values, dtype=np.float64)
            level = int(np.nanargmin(np.abs(depth)))
        select[zd] = level
    elif level not in (None, 0):
        raise ValueError(f"level {level} requested but {u_name} has no vertical dimension")
    lat_dim, lon_dim = by_kind["lat"][0], by_kind["lon"][0]
    ua, va = ua.isel(select), va.isel(select)
    if by_kind["time"]:
        td = by_kind["time"][0]
        order = (td, lat_dim, lon_dim)
        time = dataset[td].values
    else:
        order = (lat_dim, lon_dim)
        if "time" not in dataset.variables or dataset["time"].size != 1:
            raise ValueError(f"{u_name} has no time dimension and the dataset no scalar 'time'")
        time = dataset["time"].values
    u_values = ua.transpose(*order).values
    v_values = va.transpose(*order).values
    lat = dataset[lat_dim].values if lat_dim in dataset.variables else None
    lon = dataset[lon_dim].values if lon_dim in dataset.variables else None
    if lat is None or lon is None:
        raise ValueError(f"dimensions {lat_dim!r} and {lon_dim!r} need 1-D coordinate variables")
    return from_arrays(u_values, v_values, time=time, lon=lon, lat=lat, **options)
