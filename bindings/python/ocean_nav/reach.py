"""The physical limit: the minimum travel time between two points through a current field, by a
forward-reachability level set, and the time-optimal path."""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from . import _native as N
from ._native import Status, lib
from ._util import struct_with
from .errors import check
from .field import Field

MinTravelTimeOptions = N.OceanNavMinTravelTimeOptions
MinTravelTimeInfo = N.OceanNavMinTravelTimeInfo
MinTravelTimeOptions.__doc__ = '``OceanNavMinTravelTimeOptions``: grid, horizon and tolerances of the minimum-travel-time solver (see :func:`min_travel_time_options`).'
MinTravelTimeInfo.__doc__ = '``OceanNavMinTravelTimeInfo``: what the minimum-travel-time solver found (see :func:`min_travel_time`).'
# numpy view of OceanNavPathPoint (t_s, x_m, y_m, heading_rad).
PATH_DTYPE = np.dtype(N.OceanNavPathPoint)


def min_travel_time_options(**overrides) -> MinTravelTimeOptions:
    """The library's default level-set options with ``overrides``."""
    out = MinTravelTimeOptions()
    check(lib.ocean_nav_min_travel_time_options_default(ctypes.byref(out)), "ocean_nav_min_travel_time_options_default")
    return struct_with(MinTravelTimeOptions, out, overrides)


@dataclass(frozen=True)
class TimeOptimal:
    """The minimum travel time ``t_star_s`` (s), the time-optimal path (structured array of
    :data:`PATH_DTYPE`, empty when not asked for) and the solver's info."""

    t_star_s: float
    path: np.ndarray
    info: MinTravelTimeInfo


def min_travel_time(
    field: Field, start, goal, speed_mps: float, start_time_s: float = 0.0, options: MinTravelTimeOptions | None = None, path: bool = True
) -> TimeOptimal:
    """The minimum travel time from ``start`` ``(x_m, y_m)`` leaving at ``start_time_s`` to
    ``goal`` ``(x_m, y_m)`` for a vehicle of through-water speed ``speed_mps`` with free heading
    (a lower bound for any turn-rate-limited vehicle), and the time-optimal path
    (``ocean_nav_min_travel_time``). ``path=False`` computes T* alone. A goal the front does not
    reach raises :class:`~ocean_nav.errors.UnreachableError`."""
    options = min_travel_time_options() if options is None else options
    sx, sy = (float(v) for v in start[:2])
    gx, gy = (float(v) for v in goal[:2])
    t_star = ctypes.c_double(0.0)
    needed = ctypes.c_size_t(0)
    info = MinTravelTimeInfo()
    # Without a finite horizon the path's length is known only after the solve: guess, and call
    # again with the size needed when the guess was short.
    bounded = options.path_interval_s > 0 and np.isfinite(options.horizon_s)
    capacity = (int(options.horizon_s / options.path_interval_s) + 3 if bounded else 4096) if path else 0
    for _ in range(2):
        points = np.zeros(capacity, dtype=PATH_DTYPE)
        buffer = points.ctypes.data_as(ctypes.POINTER(N.OceanNavPathPoint)) if capacity else None
        status = lib.ocean_nav_min_travel_time(
            field.pointer, sx, sy, float(start_time_s), gx, gy, float(speed_mps), ctypes.byref(options),
            ctypes.byref(t_star), buffer, capacity, ctypes.byref(needed), ctypes.byref(info),
        )  # fmt: skip
        if status != Status.BUFFER_TOO_SMALL or not path:
            break
        capacity = needed.value
    check(status, "ocean_nav_min_travel_time")
    return TimeOptimal(t_star.value, points[: needed.value].copy() if capacity else np.zeros(0, dtype=PATH_DTYPE), info)
