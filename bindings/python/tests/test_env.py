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
        OceanNavEnv(render_mode="human")

