"""The minimum travel time through the binding: closed forms in still water and uniform
currents, the lower bound it sets for every controller, the path, and the error statuses."""

from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest

import ocean_nav as on
from ocean_nav import _native as N


def uniform(speed_mps: float, direction_rad: float = 0.0):
    return on.Field.analytic("uniform", peak_speed_mps=speed_mps, direction_rad=direction_rad, perturbation=0.0)


def test_default_options():
    o = on.min_travel_time_options()
    # No horizon but the field's data; a single solve (no accuracy target).
    assert (o.horizon_s, o.cfl, o.path_interval_s, o.time_order, o.use_bounds) == (float("inf"), 0.5, 10.0, 2, 0)
    assert o.target_relative_accuracy == 0.0
    assert on.min_travel_time_options(cfl=0.3).cfl == 0.3


@pytest.mark.parametrize(
    "current_mps, direction_rad, expected_s",
    [
        (0.0, 0.0, 3000.0),  # still water: distance / speed
        (0.3, 0.0, 3000.0 / 1.3),  # a following current adds to the speed
        (0.3, math.pi / 2, 3000.0 / math.sqrt(1.0 - 0.09)),  # a cross current must be cancelled
    ],
)
def test_closed_forms_in_uniform_currents(current_mps, direction_rad, expected_s):
    with uniform(current_mps, direction_rad) as field:
        r = on.min_travel_time(field, (1000.0, 2500.0), (4000.0, 2500.0), 1.0)
        assert r.t_star_s == pytest.approx(expected_s, rel=5e-3)
        assert r.info.arrival_time_s == pytest.approx(r.t_star_s) and r.info.grid_nx > 0
        p = r.path
        assert p.dtype == on.PATH_DTYPE and (p["x_m"][0], p["y_m"][0], p["t_s"][0]) == (1000.0, 2500.0, 0.0)
        assert p["t_s"][-1] == pytest.approx(r.t_star_s) and math.hypot(p["x_m"][-1] - 4000.0, p["y_m"][-1] - 2500.0) < 60.0
        steps = np.diff(p["t_s"])
        assert np.all(steps > 0) and np.all(steps <= 10.0 + 1e-9) and np.median(steps) == pytest.approx(10.0)
        t_alone = on.min_travel_time(field, (1000.0, 2500.0), (4000.0, 2500.0), 1.0, path=False)
        assert t_alone.t_star_s == r.t_star_s and t_alone.path.size == 0


def test_no_controller_beats_the_minimum_travel_time():
    with on.Field.analytic("vortex", peak_speed_mps=0.6) as field:
        mission = on.mission_options(start=(500.0, 500.0), goal=(4500.0, 4200.0))
        bound = on.min_travel_time(field, (500.0, 500.0), (4500.0, 4200.0), mission.speed_mps, options=on.min_travel_time_options(goal_radius_m=mission.goal_radius_m))
        for controller in on.ControllerKind:
            r = on.rollout(field, mission, controller)
            assert r.outcome is on.Outcome.REACHED
            assert bound.t_star_s <= r.summary.time_cost_s * 1.01, controller.name


def test_errors():
    with on.Field.analytic("spin", obstacles=[on.circle(2500.0, 2500.0, 400.0)]) as field:
        with pytest.raises(on.UnreachableError):
            on.min_travel_time(field, (500.0, 500.0), (4500.0, 4500.0), 1.0, options=on.min_travel_time_options(horizon_s=300.0))
        with pytest.raises(on.OnLandError):
            on.min_travel_time(field, (2500.0, 2500.0), (4500.0, 4500.0), 1.0)
        with pytest.raises(on.OutsideDomainError):
            on.min_travel_time(field, (500.0, 500.0), (9000.0, 4500.0), 1.0)
        with pytest.raises(on.InvalidArgumentError):
            on.min_travel_time(field, (500.0, 500.0), (4500.0, 4500.0), 0.0)
        with pytest.raises(on.InvalidArgumentError):
            on.min_travel_time(field, (500.0, 500.0), (4500.0, 4500.0), 1.0, options=on.min_travel_time_options(cfl=2.0))


def test_buffer_too_small_reports_the_size():
    with uniform(0.0) as field:
        t, needed, info = ctypes.c_double(0.0), ctypes.c_size_t(0), N.OceanNavMinTravelTimeInfo()
        one = (N.OceanNavPathPoint * 1)()
        o = on.min_travel_time_options()
        status = N.lib.ocean_nav_min_travel_time(field.pointer, 1000.0, 2500.0, 0.0, 4000.0, 2500.0, 1.0, ctypes.byref(o), ctypes.byref(t), one, 1, ctypes.byref(needed), ctypes.byref(info))
        assert status == on.Status.BUFFER_TOO_SMALL and needed.value > 100 and t.value == 0.0
