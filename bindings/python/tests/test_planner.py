"""iLQR planning through the binding: plans agree with the library's own glider step, plans that
miss the goal come back with their status, planner handles warm-start, fly receding-horizon
control, and are released once."""

from __future__ import annotations

import ctypes
import gc
import math

import numpy as np
import pytest
from native_calls import CALLS

import ocean_nav as on
from ocean_nav import _native as N

START, GOAL = [500.0, 500.0, 0.0], (4500.0, 4200.0)


@pytest.fixture(scope="module")
def vortex():
    with on.Field.analytic("vortex", peak_speed_mps=0.6) as field:
        yield field


@pytest.fixture(scope="module")
def reached(vortex):
    return on.plan(vortex, START, GOAL)


def test_default_plan_options():
    o = on.plan_options()
    assert (o.speed_mps, o.max_turn_rate_radps, o.dt_s, o.goal_radius_m) == (1.0, 0.02, 20.0, 100.0)
    assert (o.horizon_steps, o.max_iterations, o.replan_every_steps, o.feedback) == (300, 100, 1, 1)
    assert o.running_cost == on.RunningCost.GOAL_RELATIVE and o.integrator == on.Integrator.RK4
    assert on.plan_options(horizon_steps=50).horizon_steps == 50
    # Cold solves are seeded with the time-optimal path by default; the plain one stays available.
    assert o.initial_guess == on.InitialGuess.TIME_OPTIMAL and o.reserved_initial_guess == 0
    plain = on.plan_options(initial_guess=on.InitialGuess.CURRENT_COMPENSATING)
    assert plain.initial_guess == 0
    with on.Field.analytic("vortex") as field, pytest.raises(on.InvalidArgumentError):
        on.plan(field, START, GOAL, options=on.plan_options(initial_guess=7))


def test_a_plan_that_reaches_the_goal(reached):
    p = reached
    assert p.status is on.Status.OK and p.reached and p.summary.plan_status == on.PlanStatus.REACHED
    w = p.waypoints
    assert w.dtype == on.WAYPOINT_DTYPE and len(w) == p.summary.waypoint_count == p.summary.arrival_index + 1
    assert (w["x_m"][0], w["y_m"][0], w["t_s"][0]) == (500.0, 500.0, 0.0)
    np.testing.assert_allclose(np.diff(w["t_s"]), 20.0)
    assert np.all(w["medium"] == on.Medium.WATER)
    assert np.all(np.abs(w["turn_rate_radps"]) <= 0.02 + 1e-12)
    assert math.hypot(w["x_m"][-1] - GOAL[0], w["y_m"][-1] - GOAL[1]) <= 100.0
    assert p.summary.arrival_time_s == w["t_s"][-1] and p.summary.cost <= p.summary.initial_cost
    assert np.all(np.isnan(w["lat_deg"])), "an analytic field has no geographic reference"
    np.testing.assert_allclose(w["unix_time_s"] - w["t_s"], w["unix_time_s"][0] - w["t_s"][0])


def test_plan_follows_the_librarys_glider_step(vortex, reached):
    """Flying the planned turn rates with ocean_nav_glider_step lands on the next waypoints."""
    w = reached.waypoints
    for k in range(0, len(w) - 1, 17):
        s = on.step(vortex, [w["x_m"][k], w["y_m"][k], w["heading_rad"][k]], w["turn_rate_radps"][k], w["t_s"][k], 20.0)
        np.testing.assert_allclose(s.state, [w["x_m"][k + 1], w["y_m"][k + 1], w["heading_rad"][k + 1]], atol=1e-6)


def test_a_plan_that_cannot_reach_is_returned_with_its_status(vortex):
    p = on.plan(vortex, START, GOAL, options=on.plan_options(horizon_steps=10))
    assert p.status in (on.Status.UNREACHABLE, on.Status.NOT_CONVERGED) and not p.reached
    assert len(p.waypoints) == 11 and p.summary.arrival_index == -1 and math.isnan(p.summary.arrival_time_s)


def test_plan_errors(vortex):
    with on.Field.analytic("vortex", obstacles=[on.circle(2500.0, 2500.0, 300.0)]) as island:
        with pytest.raises(on.OnLandError):
            on.plan(island, [2500.0, 2500.0, 0.0], GOAL)
    with pytest.raises(on.OutsideDomainError):
        on.plan(vortex, START, (9000.0, 0.0))
    with pytest.raises(on.InvalidArgumentError):
        on.plan(vortex, [math.nan, 0.0, 0.0], GOAL)
    with pytest.raises(on.InvalidArgumentError):
        on.plan(vortex, START, GOAL, options=on.plan_options(dt_s=-1.0))
    with pytest.raises(on.InvalidArgumentError):
        on.Planner(vortex, on.plan_options(running_cost=5))


def test_plan_buffer_too_small_reports_the_size(vortex):
    needed = ctypes.c_size_t(0)
    summary = N.OceanNavPlanSummary()
    one = (N.OceanNavWaypoint * 1)()
    opts = on.plan_options()
    start = N.OceanNavState(*START)
    status = N.lib.ocean_nav_plan(vortex.pointer, ctypes.byref(start), 0.0, *GOAL, ctypes.byref(opts), one, 1, ctypes.byref(needed), ctypes.byref(summary))
    assert status == on.Status.BUFFER_TOO_SMALL and needed.value > 1 and summary.waypoint_count == 0


def test_planner_solves_warm_and_keeps_its_plan(vortex):
    # With the paper's plain initialisation a warm re-plan never needs more iterations than the
    # cold solve (a time-optimal seed kept as the plan is not an iLQR optimum).
    plain = on.plan_options(initial_guess=on.InitialGuess.CURRENT_COMPENSATING)
    reached = on.plan(vortex, START, GOAL, options=plain)
    with on.Planner(vortex, plain) as planner:
        with pytest.raises(on.InvalidArgumentError):
            planner.waypoints()  # no plan yet
        first = planner.solve(START, GOAL)
        assert first.status is on.Status.OK
        np.testing.assert_allclose(first.waypoints["x_m"], reached.waypoints["x_m"], atol=1e-9)
        w = first.waypoints
        later = planner.solve([w["x_m"][10], w["y_m"][10], w["heading_rad"][10]], GOAL, w["t_s"][10])
        stats = planner.mpc_stats()
        assert later.reached and stats.solves == 2 and stats.cold_solves == 1
        assert later.summary.iterations <= first.summary.iterations
        planner.reset()
        assert planner.mpc_stats().solves == 0 and planner.mpc_stats().last_stop_reason == -1


def test_receding_horizon_control_flies_to_the_goal(vortex):
    options = on.plan_options(horizon_steps=150)
    with on.Planner(vortex, options) as planner:
        state, t = np.array(START), 0.0
        for _ in range(300):
            u = planner.next_control(state, t, GOAL)
            assert abs(u) <= 0.02 + 1e-12
            state = on.step(vortex, state, u, t, options.dt_s).state
            t += options.dt_s
            if math.hypot(state[0] - GOAL[0], state[1] - GOAL[1]) <= options.goal_radius_m:
                break
        assert math.hypot(state[0] - GOAL[0], state[1] - GOAL[1]) <= options.goal_radius_m
        assert planner.mpc_stats().solves >= 2
        with pytest.raises(on.OutsideDomainError):
            planner.next_control([-100.0, 500.0, 0.0], t + options.dt_s, GOAL)


def test_ilqr_mpc_is_a_built_in_rollout_controller(vortex):
    r = on.rollout(vortex, on.mission_options(start=(500.0, 500.0), goal=GOAL), on.ControllerKind.ILQR_MPC)
    assert r.outcome is on.Outcome.REACHED


def test_planner_outlives_its_field_and_is_freed_once():
    before = CALLS["ocean_nav_planner_free"]
    field = on.Field.analytic("meander")
    planner = on.Planner(field)
    field.close()
    assert planner.solve([500.0, 2500.0, 0.0], (3000.0, 2500.0)).waypoints.size > 0
    planner.close()
    planner.close()
    with pytest.raises(ValueError, match="closed"):
        planner.reset()
    leaked = on.Planner(on.Field.analytic("spin"))
    del leaked, planner
    gc.collect()
    assert CALLS["ocean_nav_planner_free"] == before + 2
    N.lib.ocean_nav_planner_free(None)
