"""Python binding of ocean-nav: navigation of underwater gliders and slow surface vehicles
through ocean currents, over the library's C ABI (ctypes).

>>> import ocean_nav as on
>>> with on.Field.analytic("vortex", peak_speed_mps=0.6) as field:
...     result = on.rollout(field, on.mission_options(start=(500, 500), goal=(4500, 4200)))
>>> result.outcome
<Outcome.REACHED: 0>

The library is found through ``OCEAN_NAV_LIB`` (a path), then next to this package, then the
project's ``target/release`` (see :func:`ocean_nav._native.candidate_paths`).
"""

from ._native import (
    ActionSelection,
    ArrayGrid,
    BandCoverage,
    ControllerKind,
    InitialGuess,
    Integrator,
    LibraryNotFound,
    Medium,
    NetcdfConvention,
    ObstacleShape,
    Outcome,
    PatternKind,
    PlanStatus,
    PolicyBackend,
    RunningCost,
    Status,
    StopReason,
    TimeOutside,
    Vertical,
    lib,
)
from .errors import OceanNavError, check, last_error, status_str
from .errors import *  # noqa: F401,F403 - one exception class per status
from .errors import ERRORS as _ERRORS
from .arrays import ArrayFieldOptions
from .field import (
    AnalyticOptions,
    CurrentSample,
    Field,
    FieldInfo,
    NetcdfOptions,
    Obstacle,
    analytic_options,
    circle,
    netcdf_options,
    rectangle,
)
from .glider import GliderParams, Step, Steps, glider_params, step, step_batch
from .mission import TRAJECTORY_DTYPE, MissionOptions, Rollout, RolloutSummary, mission_options, rollout
from .planner import WAYPOINT_DTYPE, MpcStats, Plan, PlanOptions, Planner, PlanSummary, plan, plan_options
from .policy import Agent, AgentOptions, Policy, PolicyInfo, PolicyOptions, onnxruntime_library
from .reach import PATH_DTYPE, MinTravelTimeInfo, MinTravelTimeOptions, TimeOptimal, min_travel_time, min_travel_time_options
from .export import ExportFormat, export_options, export_plan, export_trajectory  # noqa: E402 - plans out


def version() -> str:
    """The loaded library's version, "MAJOR.MINOR.PATCH" (``ocean_nav_version``)."""
    return lib.ocean_nav_version().decode()


__version__ = "0.3.0"
library_path = lib.path


def _register_gymnasium_envs() -> None:
    """Registers ``OceanNav-v0`` with gymnasium when it is installed, so that
    ``gymnasium.make("ocean_nav:OceanNav-v0")`` works (gymnasium imports this package for the
    ``ocean_nav:`` prefix). The environment module itself is imported only by ``make``."""
    import importlib.util

    if importlib.util.find_spec("gymnasium") is None:
        return
    from ._gym_registration import register

    register()


_register_gymnasium_envs()

__all__ = [
    "PATH_DTYPE",
    "MinTravelTimeInfo",
    "MinTravelTimeOptions",
    "TimeOptimal",
    "min_travel_time",
    "min_travel_time_options",
    "ActionSelection",
    "Agent",
    "AgentOptions",
    "FieldInfo",
    "NetcdfConvention",
    "NetcdfOptions",
    "Policy",
    "PolicyBackend",
    "PolicyInfo",
    "PolicyOptions",
    "TimeOutside",
    "Vertical",
    "BandCoverage",
    "netcdf_options",
    "onnxruntime_library",
    "AnalyticOptions",
    "ControllerKind",
    "CurrentSample",
    "Field",
    "GliderParams",
    "Integrator",
    "LibraryNotFound",
    "Medium",
    "MissionOptions",
    "MpcStats",
    "Obstacle",
    "ObstacleShape",
    "OceanNavError",
    "Outcome",
    "PatternKind",
    "Plan",
    "PlanOptions",
    "PlanStatus",
    "InitialGuess",
    "PlanSummary",
    "Planner",
    "RunningCost",
    "StopReason",
    "WAYPOINT_DTYPE",
    "plan",
    "plan_options",
    "Rollout",
    "RolloutSummary",
    "Status",
    "Step",
    "TRAJECTORY_DTYPE",
    "analytic_options",
    "check",
    "circle",
    "glider_params",
    "last_error",
    "library_path",
    "mission_options",
    "rectangle",
    "rollout",
    "status_str",
    "step",
    "version",
    "ArrayFieldOptions",
    "ArrayGrid",
    "Steps",
    "step_batch",
    *(cls.__name__ for cls in _ERRORS.values()),
]
__all__ += ["ExportFormat", "export_options", "export_plan", "export_trajectory"]
