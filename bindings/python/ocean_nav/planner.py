"""Planning with iLQR: one-shot plans, and planner handles for repeated solves and
receding-horizon ("next control") use."""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from . import _native as N
from ._handle import Handle
from ._native import PlanStatus, Status, lib
from ._util import struct_with
from .errors import check
from .field import Field
from .glider import _state

PlanOptions = N.OceanNavPlanOptions
PlanSummary = N.OceanNavPlanSummary
MpcStats = N.OceanNavMpcStats
PlanOptions.__doc__ = "``OceanNavPlanOptions``: the iLQR planner's horizon, weights and tolerances (see :func:`plan_options`)."
PlanSummary.__doc__ = '``OceanNavPlanSummary``: how a plan ended, its cost and arrival (see :func:`plan`).'
MpcStats.__doc__ = '``OceanNavMpcStats``: counters of a receding-horizon planner (see :meth:`Planner.mpc_stats`).'
# numpy view of OceanNavWaypoint (t_s, unix_time_s, x_m, y_m, heading_rad, turn_rate_radps,
# lat_deg, lon_deg, medium, reserved).
WAYPOINT_DTYPE = np.dtype(N.OceanNavWaypoint)

# Statuses with which the library still returns a plan (and its summary).
_PLAN_STATUSES = (Status.OK, Status.NOT_CONVERGED, Status.UNREACHABLE)


def plan_options(**overrides) -> PlanOptions:
    """The library's default plan options (default vehicle, 20 s steps over 300 steps, 100 m
    goal radius, goal-relative cost, cold solves seeded with the time-optimal path, ...) with
    ``overrides``; ``initial_guess=InitialGuess.CURRENT_COMPENSATING`` restores the paper's plain
    initialisation."""
    out = PlanOptions()
    check(lib.ocean_nav_plan_options_default(ctypes.byref(out)), "ocean_nav_plan_options_default")
    return struct_with(PlanOptions, out, overrides)


@dataclass(frozen=True)
class Plan:
    """A plan: ``status`` is OK (reaches the goal), NOT_CONVERGED or UNREACHABLE (the best plan
    found, which does not); ``waypoints`` is a structured array of :data:`WAYPOINT_DTYPE`."""

    status: Status
    waypoints: np.ndarray
    summary: PlanSummary

    @property
    def reached(self) -> bool:
        """True when the plan reaches the goal circle."""
        return self.summary.plan_status == PlanStatus.REACHED


def _goal(goal) -> tuple[float, float]:
    gx, gy = (float(v) for v in goal)
    return gx, gy


def plan(field: Field, start, goal, start_time_s: float = 0.0, options: PlanOptions | None = None) -> Plan:
    """Plans from ``start`` (``[x_m, y_m, heading_rad]``) at ``start_time_s`` to ``goal``
    (``(x_m, y_m)``) by control-limited iLQR (``ocean_nav_plan``). A plan that does not reach
    the goal is returned with its status, not raised; bad input (start on land, NaN) raises."""
    options = plan_options() if options is None else options
    gx, gy = _goal(goal)
    capacity = int(options.horizon_steps) + 1
    points = np.zeros(capacity, dtype=WAYPOINT_DTYPE)
    needed = ctypes.c_size_t(0)
    summary = PlanSummary()
    status = lib.ocean_nav_plan(
        field.pointer,
        ctypes.byref(_state(start)),
        float(start_time_s),
        gx,
        gy,
        ctypes.byref(options),
        points.ctypes.data_as(ctypes.POINTER(N.OceanNavWaypoint)),
        capacity,
        ctypes.byref(needed),
        ctypes.byref(summary),
    )
    if status not in _PLAN_STATUSES:
        check(status, "ocean_nav_plan")
    return Plan(Status(status), points[: needed.value].copy(), summary)


class Planner(Handle):
    """An iLQR planner (``OceanNavPlanner``) for one field: repeated solves warm-started from
    the previous plan, and receding-horizon control. Mutable: one thread at a time."""

    _kind = "planner"

    def __init__(self, field: Field, options: PlanOptions | None = None):
        self.options = plan_options() if options is None else PlanOptions.from_buffer_copy(bytes(options))
        out = ctypes.POINTER(N.OceanNavPlanner)()
        check(lib.ocean_nav_planner_new(field.pointer, ctypes.byref(self.options), ctypes.byref(out)), "ocean_nav_planner_new")
        super().__init__(out, lib.ocean_nav_planner_free)

    def solve(self, start, goal, start_time_s: float = 0.0) -> Plan:
        """Plans like :func:`plan` and keeps the plan for :meth:`waypoints` and :meth:`next_control`."""
        gx, gy = _goal(goal)
        summary = PlanSummary()
        status = lib.ocean_nav_planner_solve(self.pointer, ctypes.byref(_state(start)), float(start_time_s), gx, gy, ctypes.byref(summary))
        if status not in _PLAN_STATUSES:
            check(status, "ocean_nav_planner_solve")
        return Plan(Status(status), self.waypoints(), summary)

    def waypoints(self) -> np.ndarray:
        """The waypoints of the last plan (``ocean_nav_planner_waypoints``)."""
        needed = ctypes.c_size_t(0)
        status = lib.ocean_nav_planner_waypoints(self.pointer, None, 0, ctypes.byref(needed))
        if status != Status.BUFFER_TOO_SMALL:
            check(status, "ocean_nav_planner_waypoints")
        points = np.zeros(needed.value, dtype=WAYPOINT_DTYPE)
        if needed.value:
            wp = points.ctypes.data_as(ctypes.POINTER(N.OceanNavWaypoint))
            check(lib.ocean_nav_planner_waypoints(self.pointer, wp, len(points), ctypes.byref(needed)), "ocean_nav_planner_waypoints")
        return points

    def next_control(self, state, t_s: float, goal) -> float:
        """The turn rate (rad/s) to command now for the measured ``state`` at ``t_s``; call once
        per step of ``options.dt_s`` (``ocean_nav_planner_next_control``)."""
        gx, gy = _goal(goal)
        out = ctypes.c_double(0.0)
        check(
            lib.ocean_nav_planner_next_control(self.pointer, ctypes.byref(_state(state)), float(t_s), gx, gy, ctypes.byref(out)),
            "ocean_nav_planner_next_control",
        )
        return out.value

    def mpc_stats(self) -> MpcStats:
        """Counters of solves and iterations since the planner was made or reset."""
        out = MpcStats()
        check(lib.ocean_nav_planner_mpc_stats(self.pointer, ctypes.byref(out)), "ocean_nav_planner_mpc_stats")
        return out

    def reset(self) -> None:
        """Forgets the plan (the next solve starts cold) and clears the counters."""
        check(lib.ocean_nav_planner_reset(self.pointer), "ocean_nav_planner_reset")
