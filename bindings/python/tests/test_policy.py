"""The learned policy through the binding: loading with ONNX Runtime and with the built-in
backend (which must agree), agents (greedy, seeded sampling, batches, history reset), handles,
every documented error, and gymnasium episodes flown by the policy."""

from __future__ import annotations

import gc
import math

import numpy as np
import pytest
from data_paths import POLICY_FIXTURE, SHIPPED_MODEL
from native_calls import CALLS

import ocean_nav as on

START, GOAL = [800.0, 900.0, 0.0], (4200.0, 4000.0)


@pytest.fixture(scope="module")
def policy():
    with on.Policy(POLICY_FIXTURE) as p:
        yield p


@pytest.fixture(scope="module")
def vortex():
    with on.Field.analytic("vortex") as field:
        yield field


def test_onnx_runtime_is_found_for_python_users():
    path = on.onnxruntime_library()
    assert path is not None and "onnxruntime" in path


def test_policy_info(policy):
    i = policy.info
    assert (i.patch_size, i.num_actions, i.history_length, i.dt_s, i.speed_mps, i.max_turn_rate_radps) == (16, 7, 3, 20.0, 1.0, 0.02)
    np.testing.assert_allclose(policy.turn_rates_radps, np.linspace(-0.02, 0.02, 7))
    assert policy.num_actions == 7


def test_greedy_decision(policy, vortex):
    with on.Agent(policy) as agent:
        u, p = agent.act(vortex, START, GOAL, 0.0)
        assert p.shape == (7,) and np.all(p >= 0) and p.sum() == pytest.approx(1.0, abs=1e-6)
        assert u == policy.turn_rates_radps[np.argmax(p)]


def test_builtin_backend_agrees_with_onnx_runtime(policy, vortex):
    with on.Policy(POLICY_FIXTURE, backend="builtin") as builtin:
        a, b = on.Agent(policy), on.Agent(builtin)
        state, t = np.array(START), 0.0
        for _ in range(4):  # a few decisions, so the history is in play
            ua, pa = a.act(vortex, state, GOAL, t)
            ub, pb = b.act(vortex, state, GOAL, t)
            np.testing.assert_allclose(pa, pb, atol=1e-5)
            assert ua == ub
            state = on.step(vortex, state, ua, t, 20.0).state
            t += 20.0


def test_reset_forgets_the_history(policy, vortex):
    agent = on.Agent(policy)
    first = agent.act(vortex, START, GOAL, 0.0)[1]
    later = agent.act(vortex, [1500.0, 1500.0, 1.0], GOAL, 20.0)[1]
    assert not np.allclose(first, later)
    agent.reset()
    np.testing.assert_array_equal(agent.act(vortex, START, GOAL, 0.0)[1], first)


def test_seeded_sampling_is_repeatable(policy, vortex):
    def draws(seed):
        agent = on.Agent(policy, selection="sample", seed=seed)
        return [agent.act(vortex, START, GOAL, 20.0 * k)[0] for k in range(12)]

    assert draws(5) == draws(5)
    assert set(draws(5)) <= set(policy.turn_rates_radps)


def test_batch_matches_single_agents(policy, vortex):
    states = np.array([START, [1000.0, 2500.0, 1.0]])
    goals = np.array([GOAL, [3000.0, 1000.0]])
    batch = on.Agent(policy, vehicle_count=2)
    turns, probs = batch.act_batch(vortex, states, goals, 0.0)
    assert turns.shape == (2,) and probs.shape == (2, 7)
    for k in range(2):
        u, p = on.Agent(policy).act(vortex, states[k], goals[k], 0.0)
        np.testing.assert_allclose(probs[k], p, atol=1e-6)
        assert turns[k] == u
    with pytest.raises(on.InvalidArgumentError):
        batch.act_batch(vortex, states[:1], goals[:1], 0.0)  # not the agent's vehicle count
    with pytest.raises(ValueError, match="goals"):
        batch.act_batch(vortex, states, goals[:1], 0.0)
    with pytest.raises(on.InvalidArgumentError):
        batch.act(vortex, START, GOAL, 0.0)  # a batch agent


def test_agent_errors(policy, vortex):
    with pytest.raises(on.InvalidArgumentError):
        on.Agent(policy, vehicle_count=0)
    with pytest.raises(on.InvalidArgumentError):
        on.Agent(policy, speed_mps=-1.0)
    with pytest.raises(ValueError, match="ActionSelection"):
        on.Agent(policy, selection="best")
    agent = on.Agent(policy)
    with pytest.raises(on.InvalidArgumentError):
        agent.act(vortex, [math.nan, 0.0, 0.0], GOAL, 0.0)


def test_load_errors(tmp_path):
    with pytest.raises(on.OceanNavFileNotFoundError):
        on.Policy(tmp_path / "absent.onnx")
    garbage = tmp_path / "garbage.onnx"
    garbage.write_bytes(b"\x08\x07not an onnx model" * 10)
    with pytest.raises((on.MalformedFileError, on.ModelContractError)):
        on.Policy(garbage)
    with pytest.raises((on.MalformedFileError, on.ModelContractError)):
        on.Policy(garbage, backend="builtin")
    # Either no runtime at that path, or (after a first successful load) a different runtime.
    with pytest.raises(on.RuntimeUnavailableError):
        on.Policy(POLICY_FIXTURE, runtime_library_path=tmp_path / "libonnxruntime.so")
    with pytest.raises(on.InvalidArgumentError):
        on.Policy(POLICY_FIXTURE, intra_op_threads=0)


def test_agents_outlive_their_policy_and_handles_are_freed_once(vortex):
    freed = CALLS["ocean_nav_policy_free"], CALLS["ocean_nav_agent_free"]
    policy = on.Policy(POLICY_FIXTURE, backend="builtin")
    agent = on.Agent(policy)
    policy.close()
    policy.close()
    assert agent.act(vortex, START, GOAL, 0.0)[1].shape == (7,)
    with pytest.raises(ValueError, match="closed"):
        on.Agent(policy)
    agent.close()
    on.Agent(on.Policy(POLICY_FIXTURE, backend="builtin"))  # both left to the garbage collector
    gc.collect()
    assert (CALLS["ocean_nav_policy_free"], CALLS["ocean_nav_agent_free"]) == (freed[0] + 2, freed[1] + 2)
    on._native.lib.ocean_nav_policy_free(None)
    on._native.lib.ocean_nav_agent_free(None)


def fly_episode(model_path, seed: int):
    """One gymnasium episode in which the policy picks every action."""
    from ocean_nav.env import OceanNavEnv

    with on.Policy(model_path) as policy:
        env = OceanNavEnv.for_policy(policy, pattern="vortex")
        agent = on.Agent(policy)
        assert env.action_space.n == policy.num_actions
        observation, info = env.reset(seed=seed)
        while True:
            _, probs = agent.act(env.field, info["state"], info["goal"], info["t_s"])
            observation, reward, terminated, truncated, info = env.step(int(np.argmax(probs)))
            assert env.observation_space.contains(observation)
            if terminated or truncated:
                break
        env.close()
        return info


def test_gymnasium_episode_flown_by_a_policy():
    info = fly_episode(POLICY_FIXTURE, seed=2)
    assert info["outcome"] in set(on.Outcome) and 0 < info["steps"] <= 300


@pytest.mark.skipif(not SHIPPED_MODEL.exists(), reason="models/policy.onnx is not in this checkout yet")
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_gymnasium_episode_flown_by_the_shipped_model_reaches_the_goal(seed):
    info = fly_episode(SHIPPED_MODEL, seed=seed)
    assert info["outcome"] == on.Outcome.REACHED and 0 < info["steps"] <= 300, info


def test_policy_observation_env_feeds_the_model_what_the_agent_feeds_it():
    """The environment's policy observation (through ``ocean_nav_policy_observe``), run through
    ONNX Runtime in Python, gives the probabilities the library's agent computes at every step."""
    import onnxruntime as ort
    from ocean_nav.env import OceanNavEnv

    session = ort.InferenceSession(str(POLICY_FIXTURE), providers=["CPUExecutionProvider"])
    with on.Policy(POLICY_FIXTURE) as policy:
        env = OceanNavEnv.for_policy(policy, pattern="meander", policy_observation=True)
        t, p, v = int(policy.info.history_length), int(policy.info.patch_size), int(policy.info.vehicle_features)
        assert env.observation_space["field"].shape == (t, 3, p, p) and env.observation_space["vehicle"].shape == (t, v)
        agent = on.Agent(policy)
        observation, info = env.reset(seed=5)
        # At the start the first observation fills the whole history.
        assert np.array_equal(observation["vehicle"][0], observation["vehicle"][-1])
        for _ in range(12):
            assert env.observation_space.contains(observation)
            _, probs = agent.act(env.field, info["state"], info["goal"], info["t_s"])
            (ort_probs,) = session.run(["probs"], {"field": observation["field"][None], "vehicle": observation["vehicle"][None]})
            np.testing.assert_allclose(ort_probs[0], probs, atol=1e-5)
            previous = observation["vehicle"][-1].copy()
            observation, _, terminated, truncated, info = env.step(int(np.argmax(probs)))
            # The history moved on by one step.
            assert np.array_equal(observation["vehicle"][-2], previous)
            if terminated or truncated:
                break
        patch, vehicle = policy.observe(env.field, info["state"], info["goal"], info["t_s"])
        assert np.array_equal(patch, observation["field"][-1]) and np.array_equal(vehicle, observation["vehicle"][-1])
        with pytest.raises(on.OceanNavError) as error:
            policy.observe(env.field, info["state"], (float("nan"), 0.0), info["t_s"])
        assert error.value.status == on.Status.INVALID_ARGUMENT
        env.close()
