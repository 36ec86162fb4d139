"""The Python envs are the C++ envs: bit-identical observations and rewards for the same seed and actions (against
a C++ trace), the vectorised env equals N single envs, state round trips, bad actions raise ValueError."""
import math
import subprocess

import numpy as np
import pytest

import vild

ENVS = ["HalfCheetah-v2", "Ant-v2", "Walker2d-v2", "Hopper-v2", "Humanoid-v2", "Pendulum-v0",
        "LunarLanderContinuous-v2"]


def actions_at(t, high):
    return np.array([high[i] * math.sin(0.1 * t + i) for i in range(len(high))])


def test_all_seven_envs_are_registered():
    assert set(ENVS) <= set(vild.env_ids())


@pytest.mark.parametrize("env_id", ENVS)
def test_env_matches_the_cpp_env_bit_for_bit_over_300_steps(env_id, env_trace):
    steps, seed = 300, 5
    lines = subprocess.run([env_trace, env_id, str(seed), str(steps)], check=True, capture_output=True,
                           text=True).stdout.splitlines()
    env = vild.make(env_id, seed=seed)
    obs, info = env.reset()
    assert isinstance(info, dict)
    row = iter(lines)
    want = [float.fromhex(x) for x in next(row).split()[1:]]
    assert obs.tolist() == want
    high = env.action_space.high
    for t in range(steps):
        obs, reward, terminated, truncated, _ = env.step(actions_at(t, high))
        f = next(row).split()
        assert reward == float.fromhex(f[0]), (t, reward)
        assert (terminated, truncated) == (f[1] == "1", f[2] == "1")
        assert obs.tolist() == [float.fromhex(x) for x in f[3:]], t
        if terminated or truncated:
            obs, _ = env.reset()
            assert obs.tolist() == [float.fromhex(x) for x in next(row).split()[1:]]


def test_spaces_have_gymnasium_fields():
    env = vild.make("HalfCheetah-v2")
    assert env.observation_space.shape == (17,)
    assert env.action_space.shape == (6,)
    assert np.all(env.action_space.low == -1.0) and np.all(env.action_space.high == 1.0)
    assert env.spec["max_episode_steps"] == 1000
    assert env.action_space.contains(env.action_space.sample(np.random.default_rng(0)))


@pytest.mark.parametrize("num_threads", [1, 3])
def test_vec_env_of_4_equals_4_single_envs_over_1200_steps_with_autoreset(num_threads):
    n, seed = 4, 11
    vec = vild.make_vec("Hopper-v2", n, num_threads=num_threads, seed=seed)
    singles = [vild.make("Hopper-v2", seed=vild.seed_for(seed, i)) for i in range(n)]
    obs, _ = vec.reset()
    assert obs.shape == (n, 11)
    for i, env in enumerate(singles):
        assert np.array_equal(obs[i], env.reset()[0])
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(1200):
        a = rng.uniform(-1, 1, size=(n, 3))
        o, r, te, tr, info = vec.step(a)
        for i, env in enumerate(singles):
            oi, ri, tei, tri, _ = env.step(a[i])
            assert r[i] == ri and te[i] == tei and tr[i] == tri
            if tei or tri:  # the VecEnv resets env i itself and keeps the last observation
                assert info["_final_observation"][i] and np.array_equal(info["final_observation"][i], oi)
                oi, _ = env.reset()
                ended += 1
            assert np.array_equal(o[i], oi)
    assert ended > 0, "some episode should have ended (auto-reset exercised)"


def test_get_state_and_set_state_replay_exactly():
    env = vild.make("Ant-v2", seed=2)
    env.reset()
    for t in range(50):
        env.step(actions_at(t, env.action_space.high))
    state = env.get_state()
    first = [env.step(actions_at(t, env.action_space.high)) for t in range(50, 100)]
    env.set_state(state)
    second = [env.step(actions_at(t, env.action_space.high)) for t in range(50, 100)]
    for a, b in zip(first, second):
        assert np.array_equal(a[0], b[0]) and a[1] == b[1]


def test_bad_actions_raise_value_error_naming_the_env():
    env = vild.make("Pendulum-v0", seed=0)
    env.reset()
    with pytest.raises(ValueError, match="Pendulum-v0"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError):
        env.step(np.array([np.nan]))
    vec = vild.make_vec("Pendulum-v0", 2)
    vec.reset()
    with pytest.raises(ValueError, match=r"\(2, 1\)"):
        vec.step(np.zeros((3, 1)))


def test_unknown_env_id_raises_value_error():
    with pytest.raises(ValueError, match="NoSuchEnv"):
        vild.make("NoSuchEnv-v0")


def test_physics_variant_reaches_the_engine_and_a_bad_one_names_the_key():
    default, pgs = vild.make("HalfCheetah-v2", seed=4), vild.make("HalfCheetah-v2", seed=4, physics="solver=pgs,iterations=1")
    assert "physics" not in default.spec["physics"] and "solver=pgs,iterations=1" in pgs.spec["physics"]
    default.reset(), pgs.reset()
    for t in range(100):
        a = actions_at(t, default.action_space.high)
        o1, o2 = default.step(a)[0], pgs.step(a)[0]
    assert np.max(np.abs(o1 - o2)) > 1e-3
    with pytest.raises(ValueError, match="solver='lcp'"):
        vild.make("HalfCheetah-v2", physics="solver=lcp")


def test_physics_state_can_be_written_to_step_from_a_given_state():
    env = vild.make("HalfCheetah-v2", seed=1)
    env.reset()
    for t in range(20):
        env.step(actions_at(t, env.action_space.high))
    state = env.get_state()
    physics = list(state.physics)  # time, qpos (9), qvel (9), qacc_warmstart (9), ctrl (6), x_lagged
    assert len(physics) == 35
    expected = env.step(actions_at(20, env.action_space.high))[0]
    fresh = vild.make("HalfCheetah-v2", seed=99)
    fresh.reset()
    s = fresh.get_state()
    s.physics = physics
    fresh.set_state(s)
    assert np.array_equal(fresh.step(actions_at(20, env.action_space.high))[0], expected)
