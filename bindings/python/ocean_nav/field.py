"""Current fields: analytic patterns and ocean-model currents loaded from NetCDF files."""

from __future__ import annotations

import ctypes
import os
from dataclasses import dataclass
from typing import Iterable

import numpy as np

from . import _native as N
from ._handle import Handle
from ._native import Medium, PatternKind, lib
from ._util import enum_code, struct_with
from .errors import check

AnalyticOptions = N.OceanNavAnalyticOptions
Obstacle = N.OceanNavObstacle
NetcdfOptions = N.OceanNavNetcdfOptions
FieldInfo = N.OceanNavFieldInfo
ForecastOptions = N.OceanNavForecastOptions


def analytic_options(kind="vortex", **overrides) -> AnalyticOptions:
    """The library's default options of pattern ``kind`` (a :class:`PatternKind`, its name, or
    its code), with ``overrides`` applied (e.g. ``peak_speed_mps=0.6``)."""
    out = AnalyticOptions()
    check(lib.ocean_nav_analytic_options_default(enum_code(PatternKind, kind), ctypes.byref(out)), "ocean_nav_analytic_options_default")
    return struct_with(AnalyticOptions, out, overrides)


def netcdf_options(base: NetcdfOptions | None = None, **overrides) -> NetcdfOptions:
    """The library's default NetCDF options (auto-detected convention and variables, the
    surface, the whole file, native resolution, strict time span), or a copy of ``base``, with
    ``overrides``; the variable-name fields (``u_variable``, ...) and ``grid_file`` (a separate
    CROCO grid file) take str (or a path); ``time_reference_unix_s`` is the model's
    initialisation time for files whose times have no reference date (NaN: an artificial
    epoch, Unix 0, and ``info().times_are_relative`` is 1)."""
    out = NetcdfOptions()
    if base is None:
        check(lib.ocean_nav_netcdf_options_default(ctypes.byref(out)), "ocean_nav_netcdf_options_default")
    else:
        out = NetcdfOptions.from_buffer_copy(bytes(base))
    names = {k: t._length_ for k, t in NetcdfOptions._fields_ if isinstance(t, type) and issubclass(t, ctypes.Array)}
    converted = {}
    for key, value in overrides.items():
        if key in names and isinstance(value, os.PathLike):
            value = os.fspath(value)
        if key in names and isinstance(value, str):
            value = value.encode("utf-8")
            if len(value) >= names[key]:
                raise ValueError(f"{key} {value!r} is longer than {names[key] - 1} bytes")
        converted[key] = value
    return struct_with(NetcdfOptions, out, converted)


def forecast_options(kind="persistence", **overrides) -> ForecastOptions:
    """The library's default forecast options (``ocean_nav_forecast_options_default``) for
    ``kind`` (a :class:`~ocean_nav._native.ForecastKind`, its name or code), with ``overrides``
    (``seed``, ``issue_time_s``, ``lag_s``, ``smoothing_scale_m``, ``eddy_amplitude_mps``, ...)."""
    out = ForecastOptions()
    check(lib.ocean_nav_forecast_options_default(ctypes.byref(out)), "ocean_nav_forecast_options_default")
    return struct_with(ForecastOptions, out, {"kind": enum_code(N.ForecastKind, kind), **overrides})


def circle(center_x_m: float, center_y_m: float, radius_m: float) -> Obstacle:
    """A circular obstacle (counts as land)."""
    return Obstacle(shape=N.ObstacleShape.CIRCLE, center_x_m=center_x_m, center_y_m=center_y_m, radius_m=radius_m)


def rectangle(min_x_m: float, min_y_m: float, max_x_m: float, max_y_m: float) -> Obstacle:
    """An axis-aligned rectangular obstacle (counts as land)."""
    return Obstacle(shape=N.ObstacleShape.RECTANGLE, min_x_m=min_x_m, min_y_m=min_y_m, max_x_m=max_x_m, max_y_m=max_y_m)


@dataclass(frozen=True)
class CurrentSample:
    """Currents at points: arrays shaped like the broadcast inputs (plus trailing axes).

    ``medium`` holds :class:`Medium` codes; ``velocity_mps[..., i]`` is ω_i (east, north);
    ``jacobian_per_s[..., i, j]`` is ∂ω_i/∂x_j.
    """

    medium: np.ndarray
    velocity_mps: np.ndarray
    jacobian_per_s: np.ndarray

    @property
    def in_water(self) -> np.ndarray:
        return self.medium == Medium.WATER


class Field(Handle):
    """A current field (``OceanNavField``). Immutable: may be shared between threads.

    Make one with :meth:`analytic`; release it with :meth:`close` or a ``with`` block (or let
    the garbage collector do it).
    """

    _kind = "field"

    def __init__(self, pointer, keep_alive=()):
        super().__init__(pointer, lib.ocean_nav_field_free, keep_alive)

    @classmethod
    def analytic(cls, kind="vortex", obstacles: Iterable[Obstacle] = (), options: AnalyticOptions | None = None, **overrides) -> "Field":
        """An analytic field: ``kind`` with the library's defaults, or ``options``, updated by
        ``overrides``; ``obstacles`` (from :func:`circle`, :func:`rectangle`) count as land."""
        opts = struct_with(AnalyticOptions, options, overrides) if options is not None else analytic_options(kind, **overrides)
        obstacle_list = list(obstacles)
        for o in obstacle_list:
            if not isinstance(o, Obstacle):
                raise TypeError(f"obstacles must be ocean_nav.Obstacle (see circle(), rectangle()), not {type(o).__name__}")
        array = (Obstacle * len(obstacle_list))(*obstacle_list) if obstacle_list else None
        out = ctypes.POINTER(N.OceanNavField)()
        check(lib.ocean_nav_field_new_analytic(ctypes.byref(opts), array, len(obstacle_list), ctypes.byref(out)), "ocean_nav_field_new_analytic")
        field = cls(out)
        field.options = opts
        field.obstacles = tuple(obstacle_list)
        return field

    @classmethod
    def load_netcdf(cls, path, options: NetcdfOptions | None = None, **overrides) -> "Field":
        """Loads the ocean current of a NetCDF file (ROMS/CROCO C-grid output or a regular CF
        lat/lon product) into a field on a local east-north plane (``ocean_nav_field_load_netcdf``).
        ``options`` (from :func:`netcdf_options`) or ``overrides`` choose the level, time window,
        box, resolution and variables. Errors name the file: ``OceanNavFileNotFoundError``,
        ``MalformedFileError``, ``MissingVariableError``, ``EmptySelectionError``, ..."""
        opts = netcdf_options(options, **overrides)
        out = ctypes.POINTER(N.OceanNavField)()
        check(lib.ocean_nav_field_load_netcdf(os.fsencode(path), ctypes.byref(opts), ctypes.byref(out)), "ocean_nav_field_load_netcdf")
        field = cls(out)
        field.path = os.fspath(path)
        return field

    @classmethod
    def load_netcdf_series(cls, paths, options: NetcdfOptions | None = None, **overrides) -> "Field":
        """Loads several NetCDF files forming one time series (same grid, times ascending from
        file to file) into one field (``ocean_nav_field_load_netcdf_series``). ``paths`` is a
        list of paths in time order, or one path whose file name holds ``*``/``?``/``[set]`` (the
        matching files sorted by name). Options as for :meth:`load_netcdf`; errors name the file
        that does not fit (``GridMismatchError``, ``MissingVariableError``, ...)."""
        entries = [paths] if isinstance(paths, (str, bytes, os.PathLike)) else list(paths)
        encoded = [os.fsencode(p) for p in entries]
        if any(b"\n" in e for e in encoded):
            raise ValueError("paths must not contain newlines")
        opts = netcdf_options(options, **overrides)
        out = ctypes.POINTER(N.OceanNavField)()
        check(lib.ocean_nav_field_load_netcdf_series(b"\n".join(encoded), ctypes.byref(opts), ctypes.byref(out)), "ocean_nav_field_load_netcdf_series")
        field = cls(out)
        field.paths = tuple(os.fspath(p) for p in entries)
        return field

    def forecast(self, kind="persistence", options: ForecastOptions | None = None, **overrides) -> "Field":
        """A forecast derived from this field, the truth (``ocean_nav_field_new_forecast``):
        persistence of the snapshot at ``issue_time_s``, a lag of ``lag_s``, Gaussian smoothing
        over ``smoothing_scale_m``, or added random eddies (``eddy_amplitude_mps``,
        ``eddy_length_scale_m``, ``seed``). Give it to :func:`ocean_nav.rollout` as ``forecast``."""
        opts = struct_with(ForecastOptions, options, overrides) if options is not None else forecast_options(kind, **overrides)
        out = ctypes.POINTER(N.OceanNavField)()
        check(lib.ocean_nav_field_new_forecast(self.pointer, ctypes.byref(opts), ctypes.byref(out)), "ocean_nav_field_new_forecast")
        field = Field(out)
        field.options = opts
        return field

    def info(self) -> FieldInfo:
        """Extent (m, and degrees when geographic), resolution, time span, time steps, start
        time and reference point (``ocean_nav_field_info``)."""
        out = FieldInfo()
        check(lib.ocean_nav_field_info(self.pointer, ctypes.byref(out)), "ocean_nav_field_info")
        return out

    def lonlat_to_xy(self, lon_deg, lat_deg) -> tuple[np.ndarray, np.ndarray]:
        """Longitude/latitude (degrees; broadcasting arrays) to the field's plane (m)."""
        return self._convert(lib.ocean_nav_field_lonlat_to_xy, "ocean_nav_field_lonlat_to_xy", lon_deg, lat_deg)

    def xy_to_lonlat(self, x_m, y_m) -> tuple[np.ndarray, np.ndarray]:
        """The field's plane (m; broadcasting arrays) to longitude/latitude (degrees)."""
        return self._convert(lib.ocean_nav_field_xy_to_lonlat, "ocean_nav_field_xy_to_lonlat", x_m, y_m)

    def _convert(self, function, name, a, b):
        a, b = np.broadcast_arrays(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64))
        out_a, out_b = np.empty(a.shape), np.empty(a.shape)
        ra, rb = ctypes.c_double(), ctypes.c_double()
        pointer = self.pointer
        for index in np.ndindex(a.shape):
            status = function(pointer, float(a[index]), float(b[index]), ctypes.byref(ra), ctypes.byref(rb))
            if status:
                check(status, name)
            out_a[index], out_b[index] = ra.value, rb.value
        return out_a, out_b

    def sample(self, x_m, y_m, t_s) -> CurrentSample:
        """Samples the current at points ``(x_m, y_m)`` (m) and times ``t_s`` (s), which
        broadcast against each other like numpy arrays. Land and points outside the domain are
        reported in ``medium``, not raised; NaN or infinite coordinates raise."""
        x, y, t = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (x_m, y_m, t_s)))
        shape = x.shape
        medium = np.empty(shape, dtype=np.int32)
        velocity = np.empty(shape + (2,), dtype=np.float64)
        jacobian = np.empty(shape + (2, 2), dtype=np.float64)
        out = N.OceanNavCurrentSample()
        ref = ctypes.byref(out)
        pointer = self.pointer
        sample = lib.ocean_nav_field_sample
        for index in np.ndindex(shape):
            status = sample(pointer, float(x[index]), float(y[index]), float(t[index]), ref)
            if status:
                check(status, "ocean_nav_field_sample")
            medium[index] = out.medium
            velocity[index] = (out.u_mps, out.v_mps)
            jacobian[index] = ((out.du_dx_per_s, out.du_dy_per_s), (out.dv_dx_per_s, out.dv_dy_per_s))
        return CurrentSample(medium, velocity, jacobian)
