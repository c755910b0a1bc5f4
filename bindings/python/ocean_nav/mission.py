"""Missions: fly a built-in controller to a goal and get the track and its costs."""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from . import _native as N
from ._native import ControllerKind, Outcome, lib
from ._util import enum_code, struct_with
from .errors import check
from .field import Field

MissionOptions = N.OceanNavMissionOptions
RolloutSummary = N.OceanNavRolloutSummary
MissionOptions.__doc__ = '``OceanNavMissionOptions``: start, goal, vehicle, step and time limit of a mission (see :func:`mission_options`).'
RolloutSummary.__doc__ = '``OceanNavRolloutSummary``: outcome and costs of a flown mission (see :func:`rollout`).'
# numpy view of OceanNavTrajectoryPoint: a structured dtype with the same field names.
TRAJECTORY_DTYPE = np.dtype(N.OceanNavTrajectoryPoint)


def mission_options(start=None, goal=None, **overrides) -> MissionOptions:
    """The library's default mission (100 m goal radius, default vehicle, 20 s steps, 6000 s
    limit) with ``start`` ``(x_m, y_m[, heading_rad])``, ``goal`` ``(x_m, y_m)`` and any
    other field in ``overrides``."""
    out = MissionOptions()
    check(lib.ocean_nav_mission_options_default(ctypes.byref(out)), "ocean_nav_mission_options_default")
    if start is not None:
        start = [float(v) for v in start]
        if len(start) not in (2, 3):
            raise ValueError("start is (x_m, y_m) or (x_m, y_m, heading_rad)")
        overrides = {"start_x_m": start[0], "start_y_m": start[1], **({"start_heading_rad": start[2]} if len(start) == 3 else {}), **overrides}
    if goal is not None:
        gx, gy = (float(v) for v in goal)
        overrides = {"goal_x_m": gx, "goal_y_m": gy, **overrides}
    return struct_with(MissionOptions, out, overrides)


def _initial_capacity(mission: MissionOptions) -> int:
    """Track points to provide up front: one per step plus the final state. When this guess
    is short (or the options are bad), the library reports the size needed and nothing else."""
    steps = mission.time_limit_s / mission.dt_s if mission.dt_s > 0 else float("nan")
    return int(steps) + 2 if np.isfinite(steps) and 0 <= steps < 10_000_000 else 0


@dataclass(frozen=True)
class Rollout:
    """A flown mission: its outcome, the track (structured array with fields ``t_s, x_m, y_m,
    heading_rad, turn_rate_radps, current_u_mps, current_v_mps``) and the summary of costs."""

    outcome: Outcome
    trajectory: np.ndarray
    summary: RolloutSummary


def rollout(field: Field, mission: MissionOptions, controller="compensating", forecast: Field | None = None) -> Rollout:
    """Flies the built-in ``controller`` (a :class:`ControllerKind`, its name or code) on
    ``mission`` through ``field`` until the goal, a grounding, leaving the domain, or the time
    limit. A start or goal on land raises :class:`~ocean_nav.errors.OnLandError`.

    With ``forecast`` (a :class:`Field`, e.g. from :meth:`Field.forecast`) the controller decides
    on it while the glider flies, and is measured, in ``field`` (``ocean_nav_rollout_forecast``)."""
    code = enum_code(ControllerKind, controller)
    pointer = field.pointer
    summary = RolloutSummary()
    needed = ctypes.c_size_t(0)
    capacity = _initial_capacity(mission)
    point_p = ctypes.POINTER(N.OceanNavTrajectoryPoint)
    for _ in range(2):
        track = np.zeros(capacity, dtype=TRAJECTORY_DTYPE)
        points = track.ctypes.data_as(point_p) if capacity else None
        if forecast is None:
            status = lib.ocean_nav_rollout(pointer, ctypes.byref(mission), code, points, capacity, ctypes.byref(needed), ctypes.byref(summary))
        else:
            status = lib.ocean_nav_rollout_forecast(
                pointer, forecast.pointer, ctypes.byref(mission), code, points, capacity, ctypes.byref(needed), ctypes.byref(summary)
            )
        if status != N.Status.BUFFER_TOO_SMALL:
            break
        capacity = needed.value
    check(status, "ocean_nav_rollout" if forecast is None else "ocean_nav_rollout_forecast")
    return Rollout(Outcome(summary.outcome), track[: needed.value].copy(), summary)
