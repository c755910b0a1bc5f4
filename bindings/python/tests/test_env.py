"""The gymnasium environment: gymnasium's own checker, one episode with a random policy, seeding,
discrete actions, and agreement with the library's rollout when replaying its commands."""

from __future__ import annotations

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import ocean_nav as on  # noqa: E402
from ocean_nav.env import OBSERVATION_NAMES, OceanNavEnv  # noqa: E402


def test_passes_gymnasiums_checker():
    from gymnasium.utils.env_checker import check_env

    env = OceanNavEnv(pattern="meander")
    check_env(env, skip_render_check=True)
    env.close()
    assert env.field.closed, "the env closes the field it made"


def test_one_episode_with_a_random_policy():
    env = gymnasium.make("OceanNav-v0", pattern="vortex", max_episode_steps=400)
    env.action_space.seed(7)
    observation, info = env.reset(seed=7)
    assert observation.shape == (len(OBSERVATION_NAMES),) and env.observation_space.contains(observation)
    start_distance = info["distance_m"]
    assert start_distance == pytest.approx(np.hypot(*(info["goal"] - info["state"][:2]))) and start_distance >= 2000.0
    total, steps = 0.0, 0
    while True:
        observation, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(observation) and np.isfinite(reward)
        total += reward
        steps += 1
        if terminated or truncated:
            break
    assert steps == info["steps"] <= 300
    assert info["outcome"] in set(on.Outcome)
    assert terminated == (info["outcome"] in (on.Outcome.REACHED, on.Outcome.GROUNDED, on.Outcome.LEFT_DOMAIN))
    # Rewards add up to the progress made (as a fraction of the start distance) plus the bonus.
    bonus = {on.Outcome.REACHED: 1.0, on.Outcome.GROUNDED: -1.0, on.Outcome.LEFT_DOMAIN: -1.0}.get(info["outcome"], 0.0)
    assert total == pytest.approx((start_distance - info["distance_m"]) / start_distance + bonus, abs=1e-9)
    env.close()


def test_seeding_makes_episodes_repeatable():
    a, b = OceanNavEnv(pattern="spin"), OceanNavEnv(pattern="spin")
    oa, _ = a.reset(seed=11)
    ob, _ = b.reset(seed=11)
    np.testing.assert_array_equal(oa, ob)
    for u in (0.01, -0.02, 0.0):
        np.testing.assert_array_equal(a.step([u])[0], b.step([u])[0])
    a.close()
    b.close()


def test_discrete_actions_and_fixed_missions():
    env = OceanNavEnv(pattern="uniform", field_options={"peak_speed_mps": 0.0}, actions=[-0.02, 0.0, 0.02])
    assert env.action_space.n == 3
    observation, info = env.reset(options={"start": (1000.0, 2500.0, 0.0), "goal": (1600.0, 2500.0)})
    np.testing.assert_allclose(observation[:4], [0.6, 0.0, 1.0, 0.0], atol=1e-6)
    steps = 0
    terminated = truncated = False
    while not (terminated or truncated):
        observation, reward, terminated, truncated, info = env.step(1)  # straight on
        steps += 1
    # 1 m/s in still water: the 100 m goal circle is 500 m away, touched during step 25.
    assert info["outcome"] is on.Outcome.REACHED and steps == 25 and info["t_s"] == pytest.approx(500.0)
    with pytest.raises(ValueError, match="not in water"):
        env.reset(options={"start": (-50.0, 2500.0), "goal": (1600.0, 2500.0)})
    env.close()


def test_replaying_a_rollouts_commands_reproduces_it():
    """The env runs the library's dynamics and mission rules: feeding it the turn rates that the
    library's rollout applied gives the same track, time and outcome."""
    with on.Field.analytic("vortex", peak_speed_mps=0.6) as field:
        mission = on.mission_options(start=(500.0, 500.0, 0.3), goal=(4500.0, 4200.0))
        r = on.rollout(field, mission, "compensating")
        env = OceanNavEnv(field, mission=mission)
        env.reset(options={"start": (500.0, 500.0, 0.3), "goal": (4500.0, 4200.0)})
        for k, u in enumerate(r.trajectory["turn_rate_radps"][:-1]):
            _, _, terminated, truncated, info = env.step([u])
            point = r.trajectory[k + 1]
            np.testing.assert_allclose(info["state"][:2], [point["x_m"], point["y_m"]], rtol=0, atol=1e-9)
        assert terminated and info["outcome"] is r.outcome
        assert info["t_s"] == pytest.approx(r.summary.time_cost_s, abs=1e-9)
        env.close()
        assert not field.closed, "a field passed in stays open"


def test_bad_configuration():
    with pytest.raises(ValueError, match="margin"):
        OceanNavEnv(bounds_m=(0.0, 400.0, 0.0, 400.0)).reset(seed=0)
    with pytest.raises(ValueError, match="actions"):
        OceanNavEnv(actions=[])
    with pytest.raises(ValueError, match="render"):
        OceanNavEnv(render_mode="ansi")  # "human" and "rgb_array" render (tests below)



def test_make_with_the_module_prefix_and_registered_step_limit():
    import subprocess
    import sys

    # A fresh interpreter: the id is found through the "ocean_nav:" prefix alone.
    code = (
        "import gymnasium\n"
        "env = gymnasium.make('ocean_nav:OceanNav-v0', pattern='spin')\n"
        "print(env.spec.max_episode_steps, type(env.unwrapped).__name__)\n"
        "env.reset(seed=1); env.step(env.action_space.sample()); env.close()\n"
    )
    from pathlib import Path

    package_root = str(Path(on.__file__).resolve().parents[1])
    import os

    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env={**os.environ, "PYTHONPATH": package_root}, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["1000", "OceanNavEnv"]
    env = gymnasium.make("OceanNav-v0", max_episode_steps=5)
    env.reset(seed=0)
    for _ in range(5):
        _, _, terminated, truncated, _ = env.step(np.array([0.0], dtype=np.float32))
    assert truncated or terminated
    env.close()


def test_stepping_after_the_end_is_an_error_not_a_second_reward():
    env = OceanNavEnv(pattern="uniform", field_options={"peak_speed_mps": 0.0})
    with pytest.raises(RuntimeError, match="before reset"):
        env.step([0.0])
    env.reset(options={"start": (1000.0, 2500.0, 0.0), "goal": (1300.0, 2500.0)})
    rewards = []
    while True:
        _, reward, terminated, truncated, info = env.step([0.0])
        rewards.append(reward)
        if terminated or truncated:
            break
    assert info["outcome"] is on.Outcome.REACHED and rewards[-1] > 1.0
    with pytest.raises(RuntimeError, match="ended"):
        env.step([0.0])
    env.reset(options={"start": (1000.0, 2500.0, 0.0), "goal": (1300.0, 2500.0)})
    env.step([0.0])  # a new episode steps again
    env.close()


def test_observation_bounds_are_finite():
    env = OceanNavEnv(pattern="meander")
    assert np.isfinite(env.observation_space.low).all() and np.isfinite(env.observation_space.high).all()
    env.close()
    from data_paths import POLICY_FIXTURE

    with on.Policy(POLICY_FIXTURE, backend="builtin") as policy:
        env = OceanNavEnv.for_policy(policy, policy_observation=True)
        for key in ("field", "vehicle"):
            space = env.observation_space[key]
            assert np.isfinite(space.low).all() and np.isfinite(space.high).all()
        observation, _ = env.reset(seed=3)
        assert env.observation_space.contains(observation)
        assert env.observation_space.contains(env.step(0)[0])
        env.close()


def test_fields_are_randomised_per_reset_reproducibly():
    from gymnasium.utils.env_checker import check_env

    spec = {"patterns": ["vortex", "meander", "spin"], "peak_speed_mps": (0.3, 1.5), "direction_rad": (-3.0, 3.0)}
    a, b = OceanNavEnv(randomize_field=spec), OceanNavEnv(randomize_field=spec)
    fields = []
    for seed in (1, 2, 3, 4, 5, 6):
        _, ia = a.reset(seed=seed)
        _, ib = b.reset(seed=seed)
        assert ia["field"] == ib["field"], "the reset seed decides the field"
        assert ia["field"]["pattern"] in spec["patterns"] and 0.3 <= ia["field"]["peak_speed_mps"] <= 1.5
        assert a.field.options.peak_speed_mps == ia["field"]["peak_speed_mps"]
        np.testing.assert_array_equal(a.field.sample(2500.0, 2000.0, 0.0).velocity_mps, b.field.sample(2500.0, 2000.0, 0.0).velocity_mps)
        fields.append(ia["field"])
    assert len({f["pattern"] for f in fields}) >= 2 and len({f["peak_speed_mps"] for f in fields}) == 6
    # Without a seed, the next reset draws again from the env's generator.
    first = a.field
    a.reset()
    assert first.closed and a.field is not first
    a.close()
    b.close()
    randomised = OceanNavEnv(randomize_field=True)
    check_env(randomised, skip_render_check=True)
    randomised.close()
    with on.Field.analytic("vortex") as given, pytest.raises(ValueError, match="field"):
        OceanNavEnv(given, randomize_field=True)
    with pytest.raises(ValueError, match="unknown PatternKind"):
        OceanNavEnv(randomize_field={"patterns": ["whirlpool"]})
    with pytest.raises(ValueError, match="range"):
        OceanNavEnv(randomize_field={"peak_speed_mps": (1.0, 0.5)})


def test_rgb_array_rendering_shows_field_track_goal_and_vehicle():
    env = OceanNavEnv(pattern="vortex", obstacles=[on.circle(2500, 2500, 400)], render_mode="rgb_array", render_size_px=200)
    env.reset(options={"start": (600.0, 600.0, 0.0), "goal": (4400.0, 4400.0)})
    for _ in range(30):
        env.step([0.01])
    frame = env.render()
    assert frame.shape == (200, 200, 3) and frame.dtype == np.uint8
    grey = np.all(frame == (120, 120, 120), axis=-1)
    assert grey[90:110, 90:110].all(), "the obstacle in the middle is land"
    assert np.all(frame == (255, 255, 255), axis=-1).sum() > 20, "the track"
    assert np.all(frame == (40, 220, 60), axis=-1)[:40, 150:].any(), "the goal, north-east"
    vx = int(round(env.state[0] / 5000 * 199))
    vy = int(round((5000 - env.state[1]) / 5000 * 199))
    assert np.all(frame[vy, vx] == (230, 40, 40)), "the vehicle"
    env.close()
    from gymnasium.utils.env_checker import check_env

    rendering = OceanNavEnv(render_mode="rgb_array", render_size_px=64)
    check_env(rendering)
    rendering.close()


def test_human_rendering_opens_a_window(monkeypatch):
    pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = OceanNavEnv(pattern="spin", render_mode="human", render_size_px=96)
    env.metadata = {**env.metadata, "render_fps": 1000}
    env.reset(seed=2)
    env.step([0.0])
    assert env.render() is None and env._window is not None
    env.close()
    assert env._window is None
