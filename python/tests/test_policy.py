"""Policies from Python: the shipped Pendulum expert, rolled out greedily with vild.make, gives the return
`vild eval` prints for the same seed; batches equal row-by-row calls; bad shapes raise ValueError."""
import os
import re
import subprocess

import numpy as np
import pytest

import vild


def expert(source_dir):
    return os.path.join(source_dir, "experts", "sac_Pendulum-v0_seed1.pt")


def test_greedy_return_equals_vild_eval_for_the_same_seed(source_dir, vild_bin):
    out = subprocess.run([vild_bin, "eval", "--policy", expert(source_dir), "--env", "Pendulum-v0", "--episodes", "1",
                          "--seed", "7"], check=True, capture_output=True, text=True).stdout
    want = float(re.search(r"mean return (-?\d+\.\d+)", out).group(1))
    policy = vild.Policy.load(expert(source_dir), env="Pendulum-v0")
    env = vild.make("Pendulum-v0", seed=7)
    obs, _ = env.reset()
    total, done = 0.0, False
    while not done:
        obs, r, term, trunc, _ = env.step(policy(obs))
        total += r
        done = term or trunc
    assert total == pytest.approx(want, abs=0.01)  # `vild eval` prints two decimals


def test_a_batch_equals_row_by_row_calls(source_dir):
    policy = vild.Policy.load(expert(source_dir), env="Pendulum-v0")
    obs = np.random.default_rng(0).normal(size=(16, 3))
    batch = policy(obs)
    assert batch.shape == (16, 1)
    assert np.array_equal(batch, np.stack([policy(o) for o in obs]))
    sampled = policy(obs, deterministic=False)
    assert sampled.shape == (16, 1) and not np.array_equal(sampled, batch)


def test_bad_observation_shape_raises_value_error(source_dir):
    policy = vild.Policy.load(expert(source_dir), env="Pendulum-v0")
    with pytest.raises(ValueError, match=r"\(B, 3\)"):
        policy(np.zeros((2, 4)))


def test_missing_policy_file_raises_file_not_found_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        vild.Policy.load(tmp_path / "none.pt", env="Pendulum-v0")
