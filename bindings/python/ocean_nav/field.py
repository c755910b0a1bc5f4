"""Current fields: analytic patterns (and, as the C API grows, fields loaded from files)."""

from __future__ import annotations

import ctypes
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


def analytic_options(kind="vortex", **overrides) -> AnalyticOptions:
    """The library's default options of pattern ``kind`` (a :class:`PatternKind`, its name, or
    its code), with ``overrides`` applied (e.g. ``peak_speed_mps=0.6``)."""
    out = AnalyticOptions()
    check(lib.ocean_nav_analytic_options_default(enum_code(PatternKind, kind), ctypes.byref(out)), "ocean_nav_analytic_options_default")
    return struct_with(AnalyticOptions, out, overrides)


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
