"""Rollouts through the binding: outcomes, the track as a numpy structured array, consistency
of track and summary, buffer sizing, and error paths."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest

import ocean_nav as on
from ocean_nav import _native as N
from ocean_nav import mission as mission_module


@pytest.fixture(scope="module")
def vortex():
    with on.Field.analytic("vortex", peak_speed_mps=0.6, obstacles=[on.circle(3800.0, 1200.0, 250.0)]) as field:
        yield field


def test_default_mission():
    m = on.mission_options()
    assert (m.goal_radius_m, m.dt_s, m.time_limit_s, m.speed_mps, m.max_turn_rate_radps) == (100.0, 20.0, 6000.0, 1.0, 0.02)
    m = on.mission_options(start=(1.0, 2.0, 0.5), goal=(3.0, 4.0), dt_s=10.0)
    assert (m.start_x_m, m.start_y_m, m.start_heading_rad, m.goal_x_m, m.goal_y_m, m.dt_s) == (1.0, 2.0, 0.5, 3.0, 4.0, 10.0)
    with pytest.raises(ValueError):
        on.mission_options(start=(1.0,))
    with pytest.raises(TypeError):
        on.mission_options(goal_z_m=1.0)


@pytest.mark.parametrize("controller", list(on.ControllerKind))
def test_both_controllers_reach_the_goal_and_the_track_agrees_with_the_summary(vortex, controller):
    m = on.mission_options(start=(500.0, 500.0), goal=(4500.0, 4200.0))
    r = on.rollout(vortex, m, controller)
    assert r.outcome is on.Outcome.REACHED and r.summary.outcome == on.Outcome.REACHED
    track = r.trajectory
    assert track.dtype == on.TRAJECTORY_DTYPE and len(track) == r.summary.steps + 1
    assert (track["x_m"][0], track["y_m"][0], track["t_s"][0]) == (500.0, 500.0, 0.0)
    assert np.all(np.diff(track["t_s"]) > 0)
    xy = np.column_stack([track["x_m"], track["y_m"]])
    assert np.sum(np.hypot(*np.diff(xy, axis=0).T)) == pytest.approx(r.summary.path_length_m, rel=1e-9)
    assert np.hypot(*(xy[-1] - [4500.0, 4200.0])) == pytest.approx(r.summary.final_distance_m, rel=1e-9)
    assert r.summary.final_distance_m <= 100.0 + 1e-6
    assert r.summary.time_cost_s == pytest.approx(track["t_s"][-1])
    assert np.all(np.abs(track["turn_rate_radps"]) <= 0.02 + 1e-12)
    # Effort counts whole steps (the last one too, though the goal is touched part-way).
    assert r.summary.control_effort == pytest.approx(np.sum(track["turn_rate_radps"][:-1] ** 2) * m.dt_s, rel=1e-12)


def test_timeouts_and_groundings_are_outcomes(vortex):
    short = on.rollout(vortex, on.mission_options(start=(500.0, 500.0), goal=(4500.0, 4200.0), time_limit_s=600.0), "straight")
    assert short.outcome is on.Outcome.TIMED_OUT and short.summary.steps == 30
    aground = on.rollout(vortex, on.mission_options(start=(3800.0, 700.0, np.pi / 2), goal=(3800.0, 2500.0)), "straight")
    assert aground.outcome is on.Outcome.GROUNDED


def test_starts_and_goals_off_the_water_raise(vortex):
    with pytest.raises(on.OnLandError) as caught:
        on.rollout(vortex, on.mission_options(start=(3800.0, 1200.0), goal=(4500.0, 4200.0)))
    assert caught.value.status is on.Status.ON_LAND and "start" in caught.value.message
    with pytest.raises(on.OutsideDomainError):
        on.rollout(vortex, on.mission_options(start=(500.0, 500.0), goal=(6000.0, 4200.0)))
    with pytest.raises(on.InvalidArgumentError):
        on.rollout(vortex, on.mission_options(start=(500.0, 500.0), goal=(4500.0, 4200.0), dt_s=-1.0))
    with pytest.raises(on.InvalidArgumentError, match="controller"):
        on.rollout(vortex, on.mission_options(start=(500.0, 500.0), goal=(4500.0, 4200.0)), 7)
    with pytest.raises(ValueError, match="ControllerKind"):
        on.rollout(vortex, on.mission_options(), "ilqr-someday")


def test_buffer_too_small_reports_the_size_and_the_binding_retries(vortex, monkeypatch):
    m = on.mission_options(start=(500.0, 500.0), goal=(4500.0, 4200.0))
    needed = ctypes.c_size_t(0)
    summary = N.OceanNavRolloutSummary()
    one = (N.OceanNavTrajectoryPoint * 1)()
    status = N.lib.ocean_nav_rollout(vortex.pointer, ctypes.byref(m), 0, one, 1, ctypes.byref(needed), ctypes.byref(summary))
    assert status == on.Status.BUFFER_TOO_SMALL and needed.value > 1
    assert summary.steps == 0, "nothing but `needed` is written"
    monkeypatch.setattr(mission_module, "_initial_capacity", lambda mission: 0)
    r = on.rollout(vortex, m, "straight")
    assert len(r.trajectory) == needed.value
