"""The vehicle: one discrete step of the library's glider dynamics, with its Jacobians."""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from . import _native as N
from ._native import Medium, lib
from ._util import struct_with
from .errors import check
from .field import Field

GliderParams = N.OceanNavGliderParams
GliderParams.__doc__ = '``OceanNavGliderParams``: speed, turn-rate limit and integrator of the vehicle (see :func:`glider_params`).'


def glider_params(**overrides) -> GliderParams:
    """The default vehicle (1 m/s, 0.02 rad/s turn-rate limit, RK4) with ``overrides``."""
    out = GliderParams()
    check(lib.ocean_nav_glider_params_default(ctypes.byref(out)), "ocean_nav_glider_params_default")
    return struct_with(GliderParams, out, overrides)


@dataclass(frozen=True)
class Step:
    """The result of :func:`step`: the next state ``[x_m, y_m, heading_rad]``, ∂next/∂state
    (3×3), ∂next/∂turn_rate (3, zero when the command saturates) and the medium reached."""

    state: np.ndarray
    jacobian_state: np.ndarray
    jacobian_control: np.ndarray
    medium: Medium


def _state(value) -> N.OceanNavState:
    if isinstance(value, N.OceanNavState):
        return value
    x, y, heading = np.asarray(value, dtype=np.float64).reshape(3)
    return N.OceanNavState(float(x), float(y), float(heading))


def step(field: Field, state, turn_rate_radps: float, t_s: float, dt_s: float, params: GliderParams | None = None) -> Step:
    """Advances the vehicle one step of ``dt_s`` from ``state`` (``[x_m, y_m, heading_rad]``) at
    time ``t_s`` under the turn-rate command (saturated at the vehicle's limit)."""
    params = glider_params() if params is None else params
    nxt = N.OceanNavState()
    a = np.empty((3, 3), dtype=np.float64)
    b = np.empty(3, dtype=np.float64)
    medium = ctypes.c_int32(-1)
    dp = ctypes.POINTER(ctypes.c_double)
    check(
        lib.ocean_nav_glider_step(
            field.pointer,
            ctypes.byref(params),
            ctypes.byref(_state(state)),
            float(turn_rate_radps),
            float(t_s),
            float(dt_s),
            ctypes.byref(nxt),
            a.ctypes.data_as(dp),
            b.ctypes.data_as(dp),
            ctypes.byref(medium),
        ),
        "ocean_nav_glider_step",
    )
    return Step(np.array([nxt.x_m, nxt.y_m, nxt.heading_rad]), a, b, Medium(medium.value))


@dataclass(frozen=True)
class Steps:
    """The result of :func:`step_batch`: per vehicle, the next state ``(n, 3)``, ∂next/∂state
    ``(n, 3, 3)``, ∂next/∂turn_rate ``(n, 3)`` and the :class:`Medium` code reached ``(n,)``."""

    state: np.ndarray
    jacobian_state: np.ndarray
    jacobian_control: np.ndarray
    medium: np.ndarray


def step_batch(field: Field, states, turn_rates_radps, t_s, dt_s: float, params: GliderParams | None = None) -> Steps:
    """Advances ``n`` vehicles one step of ``dt_s`` each in one call
    (``ocean_nav_glider_step_batch``): vehicle ``k`` from ``states[k]`` (``[x_m, y_m,
    heading_rad]``, shape ``(n, 3)``) at time ``t_s[k]`` under ``turn_rates_radps[k]``;
    ``turn_rates_radps`` and ``t_s`` broadcast to ``(n,)``. Each result equals :func:`step`'s."""
    params = glider_params() if params is None else params
    s = np.ascontiguousarray(np.asarray(states, dtype=np.float64).reshape(-1, 3))
    n = s.shape[0]
    if n > N.BATCH_MAX_COUNT:
        raise ValueError(f"{n} vehicles exceed OCEAN_NAV_BATCH_MAX_COUNT ({N.BATCH_MAX_COUNT}); split the arrays")
    rates = np.ascontiguousarray(np.broadcast_to(np.asarray(turn_rates_radps, dtype=np.float64), (n,)))
    times = np.ascontiguousarray(np.broadcast_to(np.asarray(t_s, dtype=np.float64), (n,)))
    nxt = np.empty((n, 3))
    a = np.empty((n, 3, 3))
    b = np.empty((n, 3))
    medium = np.empty(n, dtype=np.int32)
    dp, sp = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(N.OceanNavState)

    def ptr(x, t=dp):
        return x.ctypes.data_as(t) if n else None

    check(
        lib.ocean_nav_glider_step_batch(
            field.pointer,
            ctypes.byref(params),
            ptr(s, sp),
            ptr(rates),
            ptr(times),
            n,
            float(dt_s),
            ptr(nxt, sp),
            ptr(a),
            ptr(b),
            ptr(medium, ctypes.POINTER(ctypes.c_int32)),
        ),
        "ocean_nav_glider_step_batch",
    )
    return Steps(nxt, a, b, medium)
