"""Current fields: analytic patterns and ocean-model currents loaded from NetCDF files."""

from __future__ import annotations

import ctypes
import os
from dataclasses import dataclass
from typing import Iterable

import numpy as np

from . import _native as N
from ._handle import Handle
from ._native import Medium, PatternKind, TimeOutside, lib
from ._util import enum_code, struct_with
from .errors import check

AnalyticOptions = N.OceanNavAnalyticOptions
Obstacle = N.OceanNavObstacle
NetcdfOptions = N.OceanNavNetcdfOptions
FieldInfo = N.OceanNavFieldInfo
ForecastOptions = N.OceanNavForecastOptions
AnalyticOptions.__doc__ = '``OceanNavAnalyticOptions``: the parameters of an analytic field (see :func:`analytic_options`).'
Obstacle.__doc__ = '``OceanNavObstacle``: a circle or rectangle that counts as land (see :func:`circle`, :func:`rectangle`).'
NetcdfOptions.__doc__ = '``OceanNavNetcdfOptions``: what to load from a NetCDF file (see :func:`netcdf_options`).'
FieldInfo.__doc__ = "``OceanNavFieldInfo``: a field's extent, resolution, time span and reference (see :meth:`Field.info`)."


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
    epoch, Unix 0, and ``info().times_are_relative`` is 1).

    Depths (m below the sea surface): ``depth_m=50`` loads the current at 50 m, and
    ``depth_top_m=0, depth_bottom_m=200`` its mean over that band (a glider's dive), from
    z-level products or ROMS/CROCO s-coordinates; without a ``vertical`` they choose
    ``Vertical.DEPTH``/``Vertical.DEPTH_BAND`` themselves. ``band_coverage`` (a
    :class:`~ocean_nav.BandCoverage` or its name) says what becomes of points whose seabed is
    above the band's top: land (``"strict"``, the default) or their water column's mean
    (``"water_column"``)."""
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
    if "vertical" not in converted:
        if "depth_top_m" in converted or "depth_bottom_m" in converted:
            converted["vertical"] = N.Vertical.DEPTH_BAND
        elif "depth_m" in converted:
            converted["vertical"] = N.Vertical.DEPTH
    if "vertical" in converted:
        converted["vertical"] = enum_code(N.Vertical, converted["vertical"])
    if "band_coverage" in converted:
        converted["band_coverage"] = enum_code(N.BandCoverage, converted["band_coverage"])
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
        """Boolean array: True where the medium is water."""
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
    def from_arrays(
        cls,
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
        reference_lat_deg: float | None = None,
        reference_lon_deg: float | None = None,
        time_outside=TimeOutside.STRICT,
    ) -> "Field":
        """A gridded field from your own arrays (``ocean_nav_field_new_from_arrays``), with the
        semantics of a loaded file.

        ``u``, ``v``: eastward/northward current (m/s) shaped ``(time, y, x)`` (or ``(y, x)``
        for one time); NaN or masked values are land. ``time``: ``numpy.datetime64`` values or
        Unix seconds, strictly increasing. The grid is either ``lon``/``lat`` (degrees, 1-D;
        projected and regridded onto a local plane exactly as a CF file is, so the field is
        geographic) or ``x``/``y`` (metres, 1-D, evenly spaced with one spacing; geographic
        when ``reference_lat_deg``/``reference_lon_deg`` say where ``(0, 0)`` is).
        ``water_mask`` ``(y, x)``: nonzero for water. ``cell_size_m`` (0: native resolution),
        the reference point (default: the data's centre) and ``time_outside`` are the loader's
        options of the same names. The arrays are copied."""
        from .arrays import from_arrays

        return from_arrays(
            u,
            v,
            time=time,
            lon=lon,
            lat=lat,
            x=x,
            y=y,
            water_mask=water_mask,
            cell_size_m=cell_size_m,
            reference_lat_deg=reference_lat_deg,
            reference_lon_deg=reference_lon_deg,
            time_outside=time_outside,
        )

    @classmethod
    def from_xarray(cls, dataset, *, u: str | None = None, v: str | None = None, level: int | None = None, **options) -> "Field":
        """A field from an xarray ``Dataset`` with CF names, found as the file loader finds them:
        the velocities by ``standard_name`` ``eastward_sea_water_velocity``/
        ``northward_sea_water_velocity``, else ``uo``/``vo``, ``water_u``/``water_v``, ...
        (or the names ``u``, ``v`` you give); the latitude, longitude, time and vertical
        dimensions by their coordinates' ``standard_name``/``units``/``axis`` or names
        (``latitude``/``lat``, ``longitude``/``lon``, ``time``, ``depth``, ...). The level
        nearest the surface is taken unless ``level`` says which; other dimensions must have
        length 1. Times must be decoded (xarray's default). ``options`` are those of
        :meth:`from_arrays` (``cell_size_m``, ``reference_lat_deg``, ``time_outside``, ...).
        Select a region first with ``dataset.sel(...)``: one local plane covers at most
        2000 km east and west of its reference."""
        from .arrays import from_xarray

        return from_xarray(dataset, u=u, v=v, level=level, **options)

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

    def lonlat_to_xy(self, lon_deg, lat_deg, outside: str = "raise") -> tuple[np.ndarray, np.ndarray]:
        """Longitude/latitude (degrees; broadcasting arrays) to the field's plane (m), in one
        ``ocean_nav_field_lonlat_to_xy_batch`` call. Points the plane cannot hold (90° of
        longitude or more from the reference) raise :class:`~ocean_nav.OutsideDomainError`, or
        with ``outside="nan"`` come out as NaN."""
        return self._convert(lib.ocean_nav_field_lonlat_to_xy_batch, "ocean_nav_field_lonlat_to_xy_batch", lon_deg, lat_deg, outside)

    def xy_to_lonlat(self, x_m, y_m, outside: str = "raise") -> tuple[np.ndarray, np.ndarray]:
        """The field's plane (m; broadcasting arrays) to longitude/latitude (degrees, longitude
        in [-180, 180)), in one ``ocean_nav_field_xy_to_lonlat_batch`` call; ``outside`` as in
        :meth:`lonlat_to_xy`."""
        return self._convert(lib.ocean_nav_field_xy_to_lonlat_batch, "ocean_nav_field_xy_to_lonlat_batch", x_m, y_m, outside)

    def lonlat_to_xy_point(self, lon_deg: float, lat_deg: float) -> tuple[float, float]:
        """One point through the per-point call ``ocean_nav_field_lonlat_to_xy``."""
        x, y = ctypes.c_double(), ctypes.c_double()
        check(lib.ocean_nav_field_lonlat_to_xy(self.pointer, float(lon_deg), float(lat_deg), ctypes.byref(x), ctypes.byref(y)), "ocean_nav_field_lonlat_to_xy")
        return x.value, y.value

    def xy_to_lonlat_point(self, x_m: float, y_m: float) -> tuple[float, float]:
        """One point through the per-point call ``ocean_nav_field_xy_to_lonlat``."""
        lon, lat = ctypes.c_double(), ctypes.c_double()
        check(lib.ocean_nav_field_xy_to_lonlat(self.pointer, float(x_m), float(y_m), ctypes.byref(lon), ctypes.byref(lat)), "ocean_nav_field_xy_to_lonlat")
        return lon.value, lat.value

    def sample_point(self, x_m: float, y_m: float, t_s: float) -> N.OceanNavCurrentSample:
        """One point through the per-point call ``ocean_nav_field_sample``: the C struct."""
        out = N.OceanNavCurrentSample()
        check(lib.ocean_nav_field_sample(self.pointer, float(x_m), float(y_m), float(t_s), ctypes.byref(out)), "ocean_nav_field_sample")
        return out

    def _convert(self, function, name, a, b, outside):
        if outside not in ("raise", "nan"):
            raise ValueError(f"outside must be 'raise' or 'nan', not {outside!r}")
        a, b = np.broadcast_arrays(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64))
        shape = a.shape
        a, b = _flat(a), _flat(b)
        out_a, out_b = np.empty(a.size), np.empty(a.size)
        status_points = np.empty(a.size, dtype=np.int32)
        status = function(self.pointer, _dp(a), _dp(b), a.size, _dp(out_a), _dp(out_b), status_points.ctypes.data_as(_IP))
        if status and not (status == N.Status.OUTSIDE_DOMAIN and outside == "nan"):
            check(status, name)
        return out_a.reshape(shape), out_b.reshape(shape)

    def sample(self, x_m, y_m, t_s) -> CurrentSample:
        """Samples the current at points ``(x_m, y_m)`` (m) and times ``t_s`` (s), which
        broadcast against each other like numpy arrays (one ``ocean_nav_field_sample_batch``
        call). Land and points outside the domain are reported in ``medium``, not raised; NaN
        or infinite coordinates raise :class:`~ocean_nav.InvalidArgumentError`."""
        x, y, t = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (x_m, y_m, t_s)))
        shape = x.shape
        x, y, t = _flat(x), _flat(y), _flat(t)
        out = np.empty(x.size, dtype=SAMPLE_DTYPE)
        status = lib.ocean_nav_field_sample_batch(
            self.pointer, _dp(x), _dp(y), _dp(t), x.size, out.ctypes.data_as(ctypes.POINTER(N.OceanNavCurrentSample))
        )
        check(status, "ocean_nav_field_sample_batch")
        velocity = np.stack((out["u_mps"], out["v_mps"]), axis=-1).reshape(shape + (2,))
        jacobian = np.stack((out["du_dx_per_s"], out["du_dy_per_s"], out["dv_dx_per_s"], out["dv_dy_per_s"]), axis=-1)
        return CurrentSample(out["medium"].reshape(shape), velocity, jacobian.reshape(shape + (2, 2)))


# numpy view of OceanNavCurrentSample, for the batched call's output.
SAMPLE_DTYPE = np.dtype(N.OceanNavCurrentSample)
_DP = ctypes.POINTER(ctypes.c_double)
_IP = ctypes.POINTER(ctypes.c_int32)


def _flat(a: np.ndarray) -> np.ndarray:
    """A C-contiguous float64 copy (or view) of ``a``, flattened, with at most
    ``OCEAN_NAV_BATCH_MAX_COUNT`` elements."""
    if a.size > N.BATCH_MAX_COUNT:
        raise ValueError(f"{a.size} points exceed OCEAN_NAV_BATCH_MAX_COUNT ({N.BATCH_MAX_COUNT}); split the arrays")
    return np.ascontiguousarray(a, dtype=np.float64).reshape(-1)


def _dp(a: np.ndarray):
    """The array's data as ``double *`` (NULL for an empty array)."""
    return a.ctypes.data_as(_DP) if a.size else None
