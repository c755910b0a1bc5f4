"""Plans and tracks out: GeoJSON, CSV and Slocum glider goto lists (``ocean_nav_export_*``).

>>> text = export_plan(plan, "geojson")                         # doctest: +SKIP
>>> export_plan(plan, "slocum", "goto_l10.ma", min_spacing_m=2000)  # doctest: +SKIP
>>> export_trajectory(field, rollout, "csv", "track.csv")       # doctest: +SKIP

GeoJSON and Slocum lists need latitude/longitude, so a route planned on a field that is not
geographic (an analytic pattern) raises :class:`~ocean_nav.errors.UnsupportedError`; CSV
works for any route. Headings are written wrapped to (-pi, pi].
"""

from __future__ import annotations

import ctypes
import os

import numpy as np

from . import _native as N
from ._native import ExportFormat, lib
from .errors import check
from .field import Field

__all__ = ["ExportFormat", "export_options", "export_plan", "export_trajectory"]


def export_options(format: ExportFormat | str | int = ExportFormat.GEOJSON, **overrides) -> N.OceanNavExportOptions:
    """The library's export options (``ocean_nav_export_options_default``: a 100 m waypoint
    radius and 1000 m spacing for Slocum lists) in ``format`` with ``overrides``
    (``when_wpt_dist_m``, ``min_spacing_m``)."""
    out = N.OceanNavExportOptions()
    check(lib.ocean_nav_export_options_default(ctypes.byref(out)), "ocean_nav_export_options_default")
    if isinstance(format, str):
        try:
            format = ExportFormat[format.upper()]
        except KeyError:
            raise ValueError(f"unknown export format {format!r} (geojson, csv or slocum)") from None
    out.format = int(format)
    for name, value in overrides.items():
        if name not in ("when_wpt_dist_m", "min_spacing_m"):
            raise AttributeError(f"no export option {name!r}")
        setattr(out, name, value)
    return out


def _text(call, name: str) -> str:
    needed = ctypes.c_size_t(0)
    status = call(None, 0, ctypes.byref(needed))
    if status != N.Status.BUFFER_TOO_SMALL:
        check(status, name)
    buf = ctypes.create_string_buffer(needed.value)
    check(call(buf, needed.value, ctypes.byref(needed)), name)
    return buf.value.decode("utf-8")


def _points(values, dtype: np.dtype, what: str) -> np.ndarray:
    points = np.ascontiguousarray(values, dtype=dtype)
    if points.ndim != 1:
        raise ValueError(f"{what} must be a 1-D structured array")
    return points


def export_plan(plan, format: ExportFormat | str | int = "geojson", path: str | os.PathLike | None = None, **options) -> str | None:
    """Writes a plan (a :class:`~ocean_nav.Plan` or its ``waypoints`` array) in ``format``:
    returns the text, or writes the file ``path`` and returns None."""
    waypoints = _points(getattr(plan, "waypoints", plan), np.dtype(N.OceanNavWaypoint), "waypoints")
    opts = export_options(format, **options)
    p = waypoints.ctypes.data_as(ctypes.POINTER(N.OceanNavWaypoint))
    if path is not None:
        check(lib.ocean_nav_export_waypoints_file(p, len(waypoints), ctypes.byref(opts), os.fsencode(path)), "ocean_nav_export_waypoints_file")
        return None
    return _text(lambda b, c, n: lib.ocean_nav_export_waypoints(p, len(waypoints), ctypes.byref(opts), b, c, n), "ocean_nav_export_waypoints")


def export_trajectory(
    field: Field, rollout, format: ExportFormat | str | int = "geojson", path: str | os.PathLike | None = None, **options
) -> str | None:
    """Writes a rollout's track (a :class:`~ocean_nav.Rollout` or its ``trajectory`` array) in
    ``format``; ``field`` (the one it was flown in) places it in latitude/longitude and time."""
    track = _points(getattr(rollout, "trajectory", rollout), np.dtype(N.OceanNavTrajectoryPoint), "trajectory")
    opts = export_options(format, **options)
    p = track.ctypes.data_as(ctypes.POINTER(N.OceanNavTrajectoryPoint))
    if path is not None:
        status = lib.ocean_nav_export_trajectory_file(field.pointer, p, len(track), ctypes.byref(opts), os.fsencode(path))
        check(status, "ocean_nav_export_trajectory_file")
        return None
    return _text(
        lambda b, c, n: lib.ocean_nav_export_trajectory(field.pointer, p, len(track), ctypes.byref(opts), b, c, n), "ocean_nav_export_trajectory"
    )
