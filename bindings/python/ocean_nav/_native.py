"""The C ABI of libocean_nav, declared for ctypes: library location, struct layouts, enum codes
and every function's argument and return types.

This module mirrors ``include/ocean_nav.h`` one to one; ``tests/test_header.py`` parses the
header and fails when a function, parameter, struct field or enum value here differs from it.
Adding a C function to the binding is one entry in ``FUNCTIONS`` (and its structs, if new).
"""

from __future__ import annotations

import ctypes
import enum
import os
import sys
from ctypes import POINTER, c_char, c_char_p, c_double, c_float, c_int32, c_int64, c_size_t, c_uint32, c_uint64
from pathlib import Path

# The ABI this binding was written for: the library's MAJOR.MINOR must match (0.x minors may
# change the ABI); the patch level may differ. ABI evolution (the header's conventions): option
# and info structs start with `struct_size` and grow only by appending fields, each growth bumps
# the minor version; at load every versioned struct's ctypes size is checked against the
# library's own (`ocean_nav_struct_size`), so a binding of another layout fails at import.
ABI_VERSION = (0, 3)

# ---------------------------------------------------------------------------------------------
# Enumerations (int32_t codes in the ABI; values never renumbered)


class Status(enum.IntEnum):
    """``OceanNavStatus``: the result of every fallible function."""

    OK = 0
    NULL_POINTER = 1
    INVALID_ARGUMENT = 2
    BUFFER_TOO_SMALL = 3
    PANIC = 4
    FILE_NOT_FOUND = 5
    MALFORMED_FILE = 6
    MISSING_VARIABLE = 7
    GRID_MISMATCH = 8
    UNSUPPORTED = 9
    EMPTY_SELECTION = 10
    OUTSIDE_DOMAIN = 11
    ON_LAND = 12
    NOT_CONVERGED = 13
    UNREACHABLE = 14
    RUNTIME_UNAVAILABLE = 15
    MODEL_CONTRACT = 16
    INFERENCE_FAILED = 17
    INTERNAL = 18
    TOO_LARGE = 19


class PatternKind(enum.IntEnum):
    """``OceanNavPatternKind``: the analytic current patterns."""

    UNIFORM = 0
    DOUBLE_GYRE = 1
    VORTEX = 2
    MEANDER = 3
    SPIN = 4
    CENTRIPETAL = 5


class Medium(enum.IntEnum):
    """``OceanNavMedium``: what lies at a point."""

    WATER = 0
    LAND = 1
    OUTSIDE_DOMAIN = 2
    OUTSIDE_TIME = 3


class Integrator(enum.IntEnum):
    """``OceanNavIntegrator``: the time integration of one step."""

    RK4 = 0
    EULER = 1


class Outcome(enum.IntEnum):
    """``OceanNavOutcome``: how a rollout ended."""

    REACHED = 0
    GROUNDED = 1
    LEFT_DOMAIN = 2
    TIMED_OUT = 3
    FIELD_TIME_EXHAUSTED = 4


class ObstacleShape(enum.IntEnum):
    """``OceanNavObstacleShape``."""

    CIRCLE = 0
    RECTANGLE = 1


class ControllerKind(enum.IntEnum):
    """``OceanNavControllerKind``: built-in controllers of ``ocean_nav_rollout``."""

    STRAIGHT = 0
    COMPENSATING = 1
    ILQR_MPC = 2
    TIME_OPTIMAL = 3


class RunningCost(enum.IntEnum):
    """``OceanNavRunningCost``: the iLQR running cost's form."""

    GOAL_RELATIVE = 0
    PAPER_ABSOLUTE = 1


class StopReason(enum.IntEnum):
    """``OceanNavStopReason``: why an iLQR solve stopped."""

    COST_CONVERGED = 0
    STEP_CONVERGED = 1
    MAX_ITERATIONS = 2
    REGULARISATION_EXHAUSTED = 3


class NetcdfConvention(enum.IntEnum):
    """``OceanNavNetcdfConvention``: which kind of NetCDF file to expect."""

    AUTO = 0
    ROMS = 1
    CF_REGULAR = 2


class Vertical(enum.IntEnum):
    """``OceanNavVertical``: which vertical level to load."""

    SURFACE = 0
    LEVEL = 1
    DEPTH_AVERAGE = 2
    DEPTH = 3
    DEPTH_BAND = 4


class BandCoverage(enum.IntEnum):
    """``OceanNavBandCoverage``: where the seabed is shallower than a depth band's top."""

    STRICT = 0
    WATER_COLUMN = 1


class TimeOutside(enum.IntEnum):
    """``OceanNavTimeOutside``: what a loaded field answers outside its time span."""

    STRICT = 0
    HOLD_ENDS = 1


class ActionSelection(enum.IntEnum):
    """``OceanNavActionSelection``: how an agent picks its action."""

    GREEDY = 0
    SAMPLE = 1


class PolicyBackend(enum.IntEnum):
    """``OceanNavPolicyBackend``: what runs a loaded policy."""

    ONNX_RUNTIME = 0
    BUILTIN = 1


class InitialGuess(enum.IntEnum):
    """``OceanNavInitialGuess``: how an iLQR solve without a previous plan starts."""

    CURRENT_COMPENSATING = 0
    TIME_OPTIMAL = 1


class PlanStatus(enum.IntEnum):
    """``OceanNavPlanStatus``: how a plan ended."""

    REACHED = 0
    NOT_CONVERGED = 1
    UNREACHABLE = 2


class ForecastKind(enum.IntEnum):
    """``OceanNavForecastKind``: how a forecast is derived from the truth."""

    PERSISTENCE = 0
    LAG = 1
    SMOOTHED = 2
    EDDIES = 3


class ArrayGrid(enum.IntEnum):
    """``OceanNavArrayGrid``: the grid of a field made from arrays."""

    LON_LAT = 0
    XY = 1


# Each Python enum and the C enum (header name, value prefix) it mirrors.
ENUMS = {
    "OceanNavStatus": (Status, "OCEAN_NAV_STATUS_"),
    "OceanNavPatternKind": (PatternKind, "OCEAN_NAV_PATTERN_KIND_"),
    "OceanNavMedium": (Medium, "OCEAN_NAV_MEDIUM_"),
    "OceanNavIntegrator": (Integrator, "OCEAN_NAV_INTEGRATOR_"),
    "OceanNavOutcome": (Outcome, "OCEAN_NAV_OUTCOME_"),
    "OceanNavObstacleShape": (ObstacleShape, "OCEAN_NAV_OBSTACLE_SHAPE_"),
    "OceanNavControllerKind": (ControllerKind, "OCEAN_NAV_CONTROLLER_KIND_"),
    "OceanNavRunningCost": (RunningCost, "OCEAN_NAV_RUNNING_COST_"),
    "OceanNavStopReason": (StopReason, "OCEAN_NAV_STOP_REASON_"),
    "OceanNavPlanStatus": (PlanStatus, "OCEAN_NAV_PLAN_STATUS_"),
    "OceanNavNetcdfConvention": (NetcdfConvention, "OCEAN_NAV_NETCDF_CONVENTION_"),
    "OceanNavVertical": (Vertical, "OCEAN_NAV_VERTICAL_"),
    "OceanNavTimeOutside": (TimeOutside, "OCEAN_NAV_TIME_OUTSIDE_"),
    "OceanNavBandCoverage": (BandCoverage, "OCEAN_NAV_BAND_COVERAGE_"),
    "OceanNavActionSelection": (ActionSelection, "OCEAN_NAV_ACTION_SELECTION_"),
    "OceanNavPolicyBackend": (PolicyBackend, "OCEAN_NAV_POLICY_BACKEND_"),
    "OceanNavInitialGuess": (InitialGuess, "OCEAN_NAV_INITIAL_GUESS_"),
    "OceanNavForecastKind": (ForecastKind, "OCEAN_NAV_FORECAST_KIND_"),
    "OceanNavArrayGrid": (ArrayGrid, "OCEAN_NAV_ARRAY_GRID_"),
}

# ---------------------------------------------------------------------------------------------
# Structs (same names, field order and types as the header)


class _Struct(ctypes.Structure):
    """A C struct with keyword construction, a readable repr and conversion to a dict.

    Only the C fields can be set: a misspelt name (``mission.goal_x = 4500``) raises
    ``AttributeError`` instead of adding an attribute the library never sees.
    """

    def __setattr__(self, name: str, value) -> None:
        if name not in _field_names(type(self)):
            import difflib

            close = difflib.get_close_matches(name, sorted(_field_names(type(self))), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise AttributeError(f"{type(self).__name__} has no field {name!r}{hint} (fields: {', '.join(_field_names(type(self)))})")
        super().__setattr__(name, value)

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # Versioned (option and info) structs carry their size first: set it, so that outputs
        # are accepted and options made here (not by their _default()) too.
        if self._fields_ and self._fields_[0][0] == "struct_size" and "struct_size" not in kwargs:
            self.struct_size = ctypes.sizeof(self)

    def to_dict(self) -> dict:
        """The fields (without ``reserved`` and ``struct_size``) as a dict."""
        return {name: getattr(self, name) for name, _ in self._fields_ if name not in ("reserved", "struct_size")}

    def __repr__(self) -> str:
        fields = ", ".join(f"{k}={v!r}" for k, v in self.to_dict().items())
        return f"{type(self).__name__}({fields})"

    def __eq__(self, other) -> bool:
        return type(self) is type(other) and bytes(self) == bytes(other)

    __hash__ = None  # mutable


_FIELD_NAMES: dict[type, tuple[str, ...]] = {}


def _field_names(cls: type) -> tuple[str, ...]:
    """The C field names of a struct class (cached)."""
    names = _FIELD_NAMES.get(cls)
    if names is None:
        names = _FIELD_NAMES[cls] = tuple(name for name, _ in cls._fields_)
    return names


class OceanNavAnalyticOptions(_Struct):
    _fields_ = [("struct_size", c_uint32), 
        ("kind", c_int32),
        ("reserved", c_int32),
        ("width_m", c_double),
        ("height_m", c_double),
        ("cell_size_m", c_double),
        ("peak_speed_mps", c_double),
        ("length_scale_m", c_double),
        ("period_s", c_double),
        ("direction_rad", c_double),
        ("perturbation", c_double),
    ]


class OceanNavObstacle(_Struct):
    _fields_ = [
        ("shape", c_int32),
        ("reserved", c_int32),
        ("center_x_m", c_double),
        ("center_y_m", c_double),
        ("radius_m", c_double),
        ("min_x_m", c_double),
        ("min_y_m", c_double),
        ("max_x_m", c_double),
        ("max_y_m", c_double),
    ]


class OceanNavCurrentSample(_Struct):
    _fields_ = [
        ("medium", c_int32),
        ("reserved", c_int32),
        ("u_mps", c_double),
        ("v_mps", c_double),
        ("du_dx_per_s", c_double),
        ("du_dy_per_s", c_double),
        ("dv_dx_per_s", c_double),
        ("dv_dy_per_s", c_double),
    ]


class OceanNavGliderParams(_Struct):
    _fields_ = [("struct_size", c_uint32), 
        ("speed_mps", c_double),
        ("max_turn_rate_radps", c_double),
        ("integrator", c_int32),
        ("reserved", c_int32),
    ]


class OceanNavState(_Struct):
    _fields_ = [("x_m", c_double), ("y_m", c_double), ("heading_rad", c_double)]


class OceanNavMissionOptions(_Struct):
    _fields_ = [("struct_size", c_uint32), 
        ("start_x_m", c_double),
        ("start_y_m", c_double),
        ("start_heading_rad", c_double),
        ("start_time_s", c_double),
        ("goal_x_m", c_double),
        ("goal_y_m", c_double),
        ("goal_radius_m", c_double),
        ("speed_mps", c_double),
        ("max_turn_rate_radps", c_double),
        ("dt_s", c_double),
        ("time_limit_s", c_double),
        ("integrator", c_int32),
        ("reserved", c_int32),
    ]


class OceanNavTrajectoryPoint(_Struct):
    _fields_ = [
        ("t_s", c_double),
        ("x_m", c_double),
        ("y_m", c_double),
        ("heading_rad", c_double),
        ("turn_rate_radps", c_double),
        ("current_u_mps", c_double),
        ("current_v_mps", c_double),
    ]


class OceanNavRolloutSummary(_Struct):
    _fields_ = [
        ("outcome", c_int32),
        ("reserved", c_int32),
        ("time_cost_s", c_double),
        ("step_cost", c_uint64),
        ("steps", c_uint64),
        ("path_length_m", c_double),
        ("control_effort", c_double),
        ("final_distance_m", c_double),
        ("min_distance_m", c_double),
    ]


class OceanNavPlanOptions(_Struct):
    _fields_ = [("struct_size", c_uint32), 
        ("speed_mps", c_double),
        ("max_turn_rate_radps", c_double),
        ("dt_s", c_double),
        ("goal_radius_m", c_double),
        ("running_weight_x_per_m2", c_double),
        ("running_weight_y_per_m2", c_double),
        ("running_weight_heading_per_rad2", c_double),
        ("final_weight_x_per_m2", c_double),
        ("final_weight_y_per_m2", c_double),
        ("final_weight_heading_per_rad2", c_double),
        ("control_weight_s2_per_rad2", c_double),
        ("goal_heading_rad", c_double),
        ("domain_margin_m", c_double),
        ("domain_weight_relative", c_double),
        ("land_clearance_m", c_double),
        ("land_weight_relative", c_double),
        ("relative_cost_tolerance", c_double),
        ("step_tolerance", c_double),
        ("horizon_steps", c_uint32),
        ("max_iterations", c_uint32),
        ("integrator", c_int32),
        ("running_cost", c_int32),
        ("replan_every_steps", c_uint32),
        ("max_iterations_per_replan", c_uint32),
        ("feedback", c_int32),
        ("reserved", c_int32),
        ("initial_guess", c_int32),
        ("reserved_initial_guess", c_int32),
    ]


class OceanNavWaypoint(_Struct):
    _fields_ = [
        ("t_s", c_double),
        ("unix_time_s", c_double),
        ("x_m", c_double),
        ("y_m", c_double),
        ("heading_rad", c_double),
        ("turn_rate_radps", c_double),
        ("lat_deg", c_double),
        ("lon_deg", c_double),
        ("medium", c_int32),
        ("reserved", c_int32),
    ]


class OceanNavPlanSummary(_Struct):
    _fields_ = [
        ("plan_status", c_int32),
        ("stop_reason", c_int32),
        ("iterations", c_uint32),
        ("horizon_steps", c_uint32),
        ("waypoint_count", c_uint64),
        ("arrival_index", c_int64),
        ("first_infeasible_index", c_int64),
        ("infeasible_count", c_uint64),
        ("initial_cost", c_double),
        ("cost", c_double),
        ("arrival_time_s", c_double),
        ("final_distance_m", c_double),
    ]


class OceanNavMpcStats(_Struct):
    _fields_ = [
        ("solves", c_uint64),
        ("cold_solves", c_uint64),
        ("iterations", c_uint64),
        ("not_converged", c_uint64),
        ("last_stop_reason", c_int32),
        ("reserved", c_int32),
    ]


NETCDF_NAME_LEN = 64  # OCEAN_NAV_NETCDF_NAME_LEN
NETCDF_PATH_LEN = 1024  # OCEAN_NAV_NETCDF_PATH_LEN


class OceanNavNetcdfOptions(_Struct):
    _fields_ = [("struct_size", c_uint32), 
        ("convention", c_int32),
        ("vertical", c_int32),
        ("level", c_int32),
        ("time_outside", c_int32),
        ("t_start_unix_s", c_double),
        ("t_end_unix_s", c_double),
        ("south_deg", c_double),
        ("north_deg", c_double),
        ("west_deg", c_double),
        ("east_deg", c_double),
        ("cell_size_m", c_double),
        ("reference_lat_deg", c_double),
        ("reference_lon_deg", c_double),
        ("u_variable", c_char * NETCDF_NAME_LEN),
        ("v_variable", c_char * NETCDF_NAME_LEN),
        ("time_variable", c_char * NETCDF_NAME_LEN),
        ("lon_variable", c_char * NETCDF_NAME_LEN),
        ("lat_variable", c_char * NETCDF_NAME_LEN),
        ("time_reference_unix_s", c_double),
        ("grid_file", c_char * NETCDF_PATH_LEN),
        ("depth_m", c_double),
        ("depth_top_m", c_double),
        ("depth_bottom_m", c_double),
        ("band_coverage", c_int32),
    ]


class OceanNavFieldInfo(_Struct):
    _fields_ = [("struct_size", c_uint32), 
        ("x_min_m", c_double),
        ("x_max_m", c_double),
        ("y_min_m", c_double),
        ("y_max_m", c_double),
        ("cell_size_m", c_double),
        ("t_min_s", c_double),
        ("t_max_s", c_double),
        ("start_unix_s", c_double),
        ("time_steps", c_uint64),
        ("nx", c_uint64),
        ("ny", c_uint64),
        ("is_geographic", c_int32),
        ("reserved", c_int32),
        ("reference_lat_deg", c_double),
        ("reference_lon_deg", c_double),
        ("lat_min_deg", c_double),
        ("lat_max_deg", c_double),
        ("lon_min_deg", c_double),
        ("lon_max_deg", c_double),
        ("times_are_relative", c_int32),
        ("reserved_2", c_int32),
    ]


class OceanNavPolicyOptions(_Struct):
    _fields_ = [("struct_size", c_uint32), ("runtime_library_path", c_char_p), ("intra_op_threads", c_int32), ("backend", c_int32)]


class OceanNavPolicyInfo(_Struct):
    _fields_ = [("struct_size", c_uint32), 
        ("patch_size", c_uint32),
        ("num_actions", c_uint32),
        ("history_length", c_uint32),
        ("vehicle_features", c_uint32),
        ("dt_s", c_double),
        ("speed_mps", c_double),
        ("max_turn_rate_radps", c_double),
        ("cell_size_m", c_double),
    ]


class OceanNavAgentOptions(_Struct):
    _fields_ = [("struct_size", c_uint32), ("selection", c_int32), ("vehicle_count", c_uint32), ("seed", c_uint64), ("speed_mps", c_double)]


class OceanNavMinTravelTimeOptions(_Struct):
    _fields_ = [("struct_size", c_uint32), 
        ("cell_size_m", c_double),
        ("horizon_s", c_double),
        ("goal_radius_m", c_double),
        ("cfl", c_double),
        ("field_sample_interval_s", c_double),
        ("path_interval_s", c_double),
        ("use_bounds", c_int32),
        ("time_order", c_int32),
        ("bounds_x_min_m", c_double),
        ("bounds_x_max_m", c_double),
        ("bounds_y_min_m", c_double),
        ("bounds_y_max_m", c_double),
        ("target_relative_accuracy", c_double),
    ]


class OceanNavPathPoint(_Struct):
    _fields_ = [("t_s", c_double), ("x_m", c_double), ("y_m", c_double), ("heading_rad", c_double)]


class OceanNavMinTravelTimeInfo(_Struct):
    _fields_ = [("struct_size", c_uint32), 
        ("arrival_time_s", c_double),
        ("contact_x_m", c_double),
        ("contact_y_m", c_double),
        ("closure_error_m", c_double),
        ("cell_size_x_m", c_double),
        ("cell_size_y_m", c_double),
        ("grid_nx", c_uint64),
        ("grid_ny", c_uint64),
        ("steps", c_uint64),
        ("reinitialisations", c_uint64),
        ("relative_error_estimate", c_double),
        ("grids_solved", c_uint64),
    ]


# The option and info structs that start with `struct_size` (checked against the library at load).
VERSIONED_STRUCTS = (
    "OceanNavAnalyticOptions",
    "OceanNavFieldInfo",
    "OceanNavGliderParams",
    "OceanNavMissionOptions",
    "OceanNavPlanOptions",
    "OceanNavNetcdfOptions",
    "OceanNavPolicyOptions",
    "OceanNavPolicyInfo",
    "OceanNavAgentOptions",
    "OceanNavMinTravelTimeOptions",
    "OceanNavMinTravelTimeInfo",
    "OceanNavForecastOptions",
    "OceanNavExportOptions",
    "OceanNavArrayFieldOptions",
)
class OceanNavForecastOptions(_Struct):
    _fields_ = [
        ("struct_size", c_uint32),
        ("kind", c_int32),
        ("eddy_modes", c_uint32),
        ("seed", c_uint64),
        ("issue_time_s", c_double),
        ("lag_s", c_double),
        ("smoothing_scale_m", c_double),
        ("smoothing_time_step_s", c_double),
        ("horizon_s", c_double),
        ("eddy_amplitude_mps", c_double),
        ("eddy_length_scale_m", c_double),
        ("eddy_period_s", c_double),
    ]


BATCH_MAX_COUNT = 1 << 30  # OCEAN_NAV_BATCH_MAX_COUNT


class OceanNavArrayFieldOptions(_Struct):
    _fields_ = [
        ("struct_size", c_uint32),
        ("grid", c_int32),
        ("time_outside", c_int32),
        ("cell_size_m", c_double),
        ("reference_lat_deg", c_double),
        ("reference_lon_deg", c_double),
    ]


STRUCTS = {
    cls.__name__: cls
    for cls in (
        OceanNavAnalyticOptions,
        OceanNavObstacle,
        OceanNavCurrentSample,
        OceanNavGliderParams,
        OceanNavState,
        OceanNavMissionOptions,
        OceanNavTrajectoryPoint,
        OceanNavRolloutSummary,
        OceanNavPlanOptions,
        OceanNavWaypoint,
        OceanNavPlanSummary,
        OceanNavMpcStats,
        OceanNavNetcdfOptions,
        OceanNavFieldInfo,
        OceanNavPolicyOptions,
        OceanNavPolicyInfo,
        OceanNavAgentOptions,
        OceanNavMinTravelTimeOptions,
        OceanNavPathPoint,
        OceanNavMinTravelTimeInfo,
        OceanNavForecastOptions,
        OceanNavArrayFieldOptions,
    )
}


# Opaque handles: only pointers to them cross the ABI.
class OceanNavField(ctypes.Structure):
    pass


class OceanNavPlanner(ctypes.Structure):
    pass


class OceanNavPolicy(ctypes.Structure):
    pass


class OceanNavAgent(ctypes.Structure):
    pass


OPAQUE = {cls.__name__: cls for cls in (OceanNavField, OceanNavPlanner, OceanNavPolicy, OceanNavAgent)}

# ---------------------------------------------------------------------------------------------
# Functions: name -> (return type, [(parameter name, type), ...]); None is void.

status_t = c_int32
P = POINTER

FUNCTIONS: dict[str, tuple[object, list[tuple[str, object]]]] = {
    "ocean_nav_version": (c_char_p, []),
    "ocean_nav_status_str": (c_char_p, [("status", c_int32)]),
    "ocean_nav_struct_size": (status_t, [("type_name", c_char_p), ("size", P(c_uint32))]),
    "ocean_nav_set_memory_limit": (status_t, [("bytes", c_uint64)]),
    "ocean_nav_memory_limit": (status_t, [("bytes", P(c_uint64))]),
    "ocean_nav_last_error": (status_t, [("buf", P(c_char)), ("len", c_size_t), ("needed", P(c_size_t))]),
    "ocean_nav_analytic_options_default": (status_t, [("kind", c_int32), ("out", P(OceanNavAnalyticOptions))]),
    "ocean_nav_field_new_analytic": (
        status_t,
        [
            ("options", P(OceanNavAnalyticOptions)),
            ("obstacles", P(OceanNavObstacle)),
            ("obstacle_count", c_size_t),
            ("out", P(P(OceanNavField))),
        ],
    ),
    "ocean_nav_field_sample": (
        status_t,
        [("field", P(OceanNavField)), ("x_m", c_double), ("y_m", c_double), ("t_s", c_double), ("out", P(OceanNavCurrentSample))],
    ),
    "ocean_nav_field_free": (None, [("field", P(OceanNavField))]),
    "ocean_nav_glider_params_default": (status_t, [("out", P(OceanNavGliderParams))]),
    "ocean_nav_glider_step": (
        status_t,
        [
            ("field", P(OceanNavField)),
            ("params", P(OceanNavGliderParams)),
            ("state", P(OceanNavState)),
            ("turn_rate_radps", c_double),
            ("t_s", c_double),
            ("dt_s", c_double),
            ("next", P(OceanNavState)),
            ("jacobian_state", P(c_double)),
            ("jacobian_control", P(c_double)),
            ("medium", P(c_int32)),
        ],
    ),
    "ocean_nav_mission_options_default": (status_t, [("out", P(OceanNavMissionOptions))]),
    "ocean_nav_rollout": (
        status_t,
        [
            ("field", P(OceanNavField)),
            ("mission", P(OceanNavMissionOptions)),
            ("controller", c_int32),
            ("points", P(OceanNavTrajectoryPoint)),
            ("capacity", c_size_t),
            ("needed", P(c_size_t)),
            ("summary", P(OceanNavRolloutSummary)),
        ],
    ),
    "ocean_nav_plan_options_default": (status_t, [("out", P(OceanNavPlanOptions))]),
    "ocean_nav_plan": (
        status_t,
        [
            ("field", P(OceanNavField)),
            ("start", P(OceanNavState)),
            ("start_time_s", c_double),
            ("goal_x_m", c_double),
            ("goal_y_m", c_double),
            ("options", P(OceanNavPlanOptions)),
            ("waypoints", P(OceanNavWaypoint)),
            ("capacity", c_size_t),
            ("needed", P(c_size_t)),
            ("summary", P(OceanNavPlanSummary)),
        ],
    ),
    "ocean_nav_planner_new": (
        status_t,
        [("field", P(OceanNavField)), ("options", P(OceanNavPlanOptions)), ("out", P(P(OceanNavPlanner)))],
    ),
    "ocean_nav_planner_solve": (
        status_t,
        [
            ("planner", P(OceanNavPlanner)),
            ("start", P(OceanNavState)),
            ("start_time_s", c_double),
            ("goal_x_m", c_double),
            ("goal_y_m", c_double),
            ("summary", P(OceanNavPlanSummary)),
        ],
    ),
    "ocean_nav_planner_waypoints": (
        status_t,
        [("planner", P(OceanNavPlanner)), ("waypoints", P(OceanNavWaypoint)), ("capacity", c_size_t), ("needed", P(c_size_t))],
    ),
    "ocean_nav_planner_next_control": (
        status_t,
        [
            ("planner", P(OceanNavPlanner)),
            ("state", P(OceanNavState)),
            ("t_s", c_double),
            ("goal_x_m", c_double),
            ("goal_y_m", c_double),
            ("turn_rate_radps", P(c_double)),
        ],
    ),
    "ocean_nav_planner_mpc_stats": (status_t, [("planner", P(OceanNavPlanner)), ("out", P(OceanNavMpcStats))]),
    "ocean_nav_planner_reset": (status_t, [("planner", P(OceanNavPlanner))]),
    "ocean_nav_planner_free": (None, [("planner", P(OceanNavPlanner))]),
    "ocean_nav_netcdf_options_default": (status_t, [("out", P(OceanNavNetcdfOptions))]),
    "ocean_nav_field_load_netcdf": (
        status_t,
        [("path", c_char_p), ("options", P(OceanNavNetcdfOptions)), ("out", P(P(OceanNavField)))],
    ),
    "ocean_nav_field_info": (status_t, [("field", P(OceanNavField)), ("out", P(OceanNavFieldInfo))]),
    "ocean_nav_field_lonlat_to_xy": (
        status_t,
        [("field", P(OceanNavField)), ("lon_deg", c_double), ("lat_deg", c_double), ("x_m", P(c_double)), ("y_m", P(c_double))],
    ),
    "ocean_nav_field_xy_to_lonlat": (
        status_t,
        [("field", P(OceanNavField)), ("x_m", c_double), ("y_m", c_double), ("lon_deg", P(c_double)), ("lat_deg", P(c_double))],
    ),
    "ocean_nav_policy_options_default": (status_t, [("out", P(OceanNavPolicyOptions))]),
    "ocean_nav_policy_load": (
        status_t,
        [("path", c_char_p), ("options", P(OceanNavPolicyOptions)), ("out", P(P(OceanNavPolicy)))],
    ),
    "ocean_nav_policy_info": (
        status_t,
        [
            ("policy", P(OceanNavPolicy)),
            ("info", P(OceanNavPolicyInfo)),
            ("turn_rates_radps", P(c_double)),
            ("capacity", c_size_t),
            ("needed", P(c_size_t)),
        ],
    ),
    "ocean_nav_policy_observe": (
        status_t,
        [
            ("policy", P(OceanNavPolicy)),
            ("field", P(OceanNavField)),
            ("state", P(OceanNavState)),
            ("speed_mps", c_double),
            ("goal_x_m", c_double),
            ("goal_y_m", c_double),
            ("t_s", c_double),
            ("patch", P(c_float)),
            ("patch_capacity", c_size_t),
            ("vehicle", P(c_float)),
            ("vehicle_capacity", c_size_t),
        ],
    ),
    "ocean_nav_policy_free": (None, [("policy", P(OceanNavPolicy))]),
    "ocean_nav_agent_options_default": (status_t, [("out", P(OceanNavAgentOptions))]),
    "ocean_nav_agent_new": (
        status_t,
        [("policy", P(OceanNavPolicy)), ("options", P(OceanNavAgentOptions)), ("out", P(P(OceanNavAgent)))],
    ),
    "ocean_nav_agent_reset": (status_t, [("agent", P(OceanNavAgent))]),
    "ocean_nav_agent_act": (
        status_t,
        [
            ("agent", P(OceanNavAgent)),
            ("field", P(OceanNavField)),
            ("state", P(OceanNavState)),
            ("goal_x_m", c_double),
            ("goal_y_m", c_double),
            ("t_s", c_double),
            ("turn_rate_radps", P(c_double)),
            ("probabilities", P(c_double)),
            ("capacity", c_size_t),
        ],
    ),
    "ocean_nav_agent_act_batch": (
        status_t,
        [
            ("agent", P(OceanNavAgent)),
            ("field", P(OceanNavField)),
            ("states", P(OceanNavState)),
            ("goals_xy", P(c_double)),
            ("count", c_size_t),
            ("t_s", c_double),
            ("turn_rates_radps", P(c_double)),
            ("probabilities", P(c_double)),
            ("capacity", c_size_t),
        ],
    ),
    "ocean_nav_agent_free": (None, [("agent", P(OceanNavAgent))]),
    "ocean_nav_min_travel_time_options_default": (status_t, [("out", P(OceanNavMinTravelTimeOptions))]),
    "ocean_nav_min_travel_time": (
        status_t,
        [
            ("field", P(OceanNavField)),
            ("start_x_m", c_double),
            ("start_y_m", c_double),
            ("start_time_s", c_double),
            ("goal_x_m", c_double),
            ("goal_y_m", c_double),
            ("speed_mps", c_double),
            ("options", P(OceanNavMinTravelTimeOptions)),
            ("t_star_s", P(c_double)),
            ("path", P(OceanNavPathPoint)),
            ("capacity", c_size_t),
            ("needed", P(c_size_t)),
            ("info", P(OceanNavMinTravelTimeInfo)),
        ],
    ),
    "ocean_nav_field_load_netcdf_series": (
        status_t,
        [("paths", c_char_p), ("options", P(OceanNavNetcdfOptions)), ("out", P(P(OceanNavField)))],
    ),
    "ocean_nav_forecast_options_default": (status_t, [("out", P(OceanNavForecastOptions))]),
    "ocean_nav_field_new_forecast": (
        status_t,
        [("truth", P(OceanNavField)), ("options", P(OceanNavForecastOptions)), ("out", P(P(OceanNavField)))],
    ),
    "ocean_nav_rollout_forecast": (
        status_t,
        [
            ("field", P(OceanNavField)),
            ("forecast", P(OceanNavField)),
            ("mission", P(OceanNavMissionOptions)),
            ("controller", c_int32),
            ("points", P(OceanNavTrajectoryPoint)),
            ("capacity", c_size_t),
            ("needed", P(c_size_t)),
            ("summary", P(OceanNavRolloutSummary)),
        ],
    ),
    "ocean_nav_field_sample_batch": (
        status_t,
        [
            ("field", P(OceanNavField)),
            ("x_m", P(c_double)),
            ("y_m", P(c_double)),
            ("t_s", P(c_double)),
            ("count", c_size_t),
            ("samples", P(OceanNavCurrentSample)),
        ],
    ),
    "ocean_nav_field_lonlat_to_xy_batch": (
        status_t,
        [
            ("field", P(OceanNavField)),
            ("lon_deg", P(c_double)),
            ("lat_deg", P(c_double)),
            ("count", c_size_t),
            ("x_m", P(c_double)),
            ("y_m", P(c_double)),
            ("point_status", P(c_int32)),
        ],
    ),
    "ocean_nav_field_xy_to_lonlat_batch": (
        status_t,
        [
            ("field", P(OceanNavField)),
            ("x_m", P(c_double)),
            ("y_m", P(c_double)),
            ("count", c_size_t),
            ("lon_deg", P(c_double)),
            ("lat_deg", P(c_double)),
            ("point_status", P(c_int32)),
        ],
    ),
    "ocean_nav_glider_step_batch": (
        status_t,
        [
            ("field", P(OceanNavField)),
            ("params", P(OceanNavGliderParams)),
            ("states", P(OceanNavState)),
            ("turn_rates_radps", P(c_double)),
            ("t_s", P(c_double)),
            ("count", c_size_t),
            ("dt_s", c_double),
            ("next", P(OceanNavState)),
            ("jacobian_state", P(c_double)),
            ("jacobian_control", P(c_double)),
            ("medium", P(c_int32)),
        ],
    ),
    "ocean_nav_array_field_options_default": (status_t, [("out", P(OceanNavArrayFieldOptions))]),
    "ocean_nav_field_new_from_arrays": (
        status_t,
        [
            ("options", P(OceanNavArrayFieldOptions)),
            ("x", P(c_double)),
            ("nx", c_size_t),
            ("y", P(c_double)),
            ("ny", c_size_t),
            ("times_unix_s", P(c_double)),
            ("nt", c_size_t),
            ("u_mps", P(c_double)),
            ("v_mps", P(c_double)),
            ("values_len", c_size_t),
            ("water_mask", P(ctypes.c_uint8)),
            ("water_mask_len", c_size_t),
            ("out", P(P(OceanNavField))),
        ],
    ),
}

# ---------------------------------------------------------------------------------------------
# Exports (src/ffi/export.rs; used by ocean_nav.export)


class ExportFormat(enum.IntEnum):
    """``OceanNavExportFormat``: the file formats of the exports."""

    GEOJSON = 0
    CSV = 1
    SLOCUM = 2


ENUMS["OceanNavExportFormat"] = (ExportFormat, "OCEAN_NAV_EXPORT_FORMAT_")


class OceanNavExportOptions(_Struct):
    _fields_ = [
        ("struct_size", c_uint32),
        ("format", c_int32),
        ("reserved", c_int32),
        ("when_wpt_dist_m", c_double),
        ("min_spacing_m", c_double),
    ]


STRUCTS["OceanNavExportOptions"] = OceanNavExportOptions
_export_text = [("options", P(OceanNavExportOptions)), ("buf", c_char_p), ("capacity", c_size_t), ("needed", P(c_size_t))]
FUNCTIONS.update(
    {
        "ocean_nav_export_options_default": (status_t, [("out", P(OceanNavExportOptions))]),
        "ocean_nav_export_waypoints": (status_t, [("waypoints", P(OceanNavWaypoint)), ("count", c_size_t)] + _export_text),
        "ocean_nav_export_waypoints_file": (
            status_t,
            [("waypoints", P(OceanNavWaypoint)), ("count", c_size_t), ("options", P(OceanNavExportOptions)), ("path", c_char_p)],
        ),
        "ocean_nav_export_trajectory": (
            status_t,
            [("field", P(OceanNavField)), ("points", P(OceanNavTrajectoryPoint)), ("count", c_size_t)] + _export_text,
        ),
        "ocean_nav_export_trajectory_file": (
            status_t,
            [
                ("field", P(OceanNavField)),
                ("points", P(OceanNavTrajectoryPoint)),
                ("count", c_size_t),
                ("options", P(OceanNavExportOptions)),
                ("path", c_char_p),
            ],
        ),
    }
)

# ---------------------------------------------------------------------------------------------
# Locating and loading the library


class LibraryNotFound(ImportError):
    """libocean_nav could not be found or loaded, or is of another ABI version."""


def _library_file_name() -> str:
    if sys.platform == "darwin":
        return "libocean_nav.dylib"
    if sys.platform == "win32":
        return "ocean_nav.dll"
    return "libocean_nav.so"


def candidate_paths() -> list[Path]:
    """Where the library is looked for, in order (``OCEAN_NAV_LIB`` is handled separately):
    next to the package (where a wheel or ``pip install`` puts it), then, only when the package
    is used from a checkout of the project (``bindings/python/ocean_nav``),
    ``$CARGO_TARGET_DIR/release`` and the project's ``target/release``."""
    name = _library_file_name()
    package_dir = Path(__file__).resolve().parent
    candidates = [package_dir / name]
    project_root = package_dir.parents[2]  # bindings/python/ocean_nav -> project root
    if package_dir.parent.name == "python" and (project_root / "Cargo.toml").is_file():
        target = os.environ.get("CARGO_TARGET_DIR")
        if target:
            target_path = Path(target)
            if not target_path.is_absolute():
                target_path = project_root / target_path
            candidates.append(target_path / "release" / name)
        candidates.append(project_root / "target" / "release" / name)
    return candidates


def _load() -> tuple[ctypes.CDLL, str]:
    override = os.environ.get("OCEAN_NAV_LIB")
    if override:
        path = Path(override)
        if path.is_dir():
            path = path / _library_file_name()
        try:
            return ctypes.CDLL(str(path)), str(path)
        except OSError as e:
            raise LibraryNotFound(f"OCEAN_NAV_LIB={override!r} cannot be loaded: {e}") from e
    tried = []
    for path in candidate_paths():
        if path.is_file():
            try:
                return ctypes.CDLL(str(path)), str(path)
            except OSError as e:
                tried.append(f"{path} ({e})")
        else:
            tried.append(f"{path} (missing)")
    # Finally the system's loader: an install by scripts/install.sh into a searched prefix.
    # The soname policy of build.rs: libocean_nav.so.MAJOR, libocean_nav.so.0.MINOR before 1.0.
    major_minor = f"{ABI_VERSION[0]}.{ABI_VERSION[1]}" if ABI_VERSION[0] == 0 else f"{ABI_VERSION[0]}"
    soname = f"libocean_nav.so.{major_minor}" if sys.platform.startswith("linux") else _library_file_name()
    try:
        return ctypes.CDLL(soname), soname
    except OSError as e:
        tried.append(f"{soname} via the system loader ({e})")
    raise LibraryNotFound(
        "libocean_nav not found. Install the wheel (scripts/build-wheel.sh), or build the library with "
        "`cargo build --release --all-features` and then `pip install ./bindings/python` (which copies it in), "
        "or set OCEAN_NAV_LIB to its path. Tried:\n  "
        + "\n  ".join(tried)
    )


class _Functions:
    """The declared C functions as attributes (``lib.ocean_nav_version()``); tests may wrap them."""

    def __init__(self, cdll: ctypes.CDLL, path: str):
        self._cdll = cdll
        self.path = path
        missing = []
        for name, (restype, params) in FUNCTIONS.items():
            try:
                function = getattr(cdll, name)
            except AttributeError:
                missing.append(name)
                continue
            function.restype = restype
            function.argtypes = [t for _, t in params]
            setattr(self, name, function)
        if missing:
            raise LibraryNotFound(f"{path} lacks {', '.join(missing)}: it is older than this binding")


def _open() -> _Functions:
    cdll, path = _load()
    functions = _Functions(cdll, path)
    version = functions.ocean_nav_version().decode()
    try:
        major, minor = (int(p) for p in version.split(".")[:2])
    except ValueError as e:
        raise LibraryNotFound(f"{path} reports an unreadable version {version!r}") from e
    if (major, minor) != ABI_VERSION:
        raise LibraryNotFound(
            f"{path} is ocean-nav {version}; this binding needs {ABI_VERSION[0]}.{ABI_VERSION[1]}.x (set OCEAN_NAV_LIB to a matching build)"
        )
    for name in VERSIONED_STRUCTS:
        size = c_uint32(0)
        status = functions.ocean_nav_struct_size(name.encode(), ctypes.byref(size))
        if status != Status.OK or size.value != ctypes.sizeof(STRUCTS[name]):
            raise LibraryNotFound(
                f"{path}: {name} is {size.value} bytes in the library and {ctypes.sizeof(STRUCTS[name])} in this binding (status {status}): "
                "the binding and the library were written for different layouts"
            )
    return functions


lib = _open()
