#!/usr/bin/python3
"""Env steps per second from Python (the vild module) for one env and for make_vec, next to `vild bench env`'s C++
figures (issue 35). Actions are drawn once up front (uniform in the bounds), so that the loop measures the
binding and the env, not NumPy's generator. Interleave with `vild bench env` and quote medians.

Usage: PYTHONPATH=build/python /usr/bin/python3 bench/python_env.py [--env HalfCheetah-v2] [--steps 5000]
       [--num-envs 8] [--threads 2] [--rounds 3]
       PYTHONPATH=build/python /usr/bin/python3 bench/python_env.py --policy FILE --env ID [--batch 256]
"""
import argparse
import statistics
import time

import numpy as np

import vild


def single(env_id, steps, rng):
    env = vild.make(env_id, seed=0)
    env.reset()
    actions = rng.uniform(-1, 1, size=(steps, env.action_space.shape[0]))
    step, reset = env.step, env.reset
    t0 = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = step(a)
        if term or trunc:
            reset()
    return steps / (time.perf_counter() - t0)


def raw_core(env_id, steps, rng):
    """The extension's own Env without the Python wrapper class (what the binding itself costs)."""
    env = vild._vild.Env(env_id, "legacy")
    env.reset(0)
    actions = rng.uniform(-1, 1, size=(steps, len(env.spec["act_low"])))
    step = env.step
    t0 = time.perf_counter()
    for a in actions:
        _, _, term, trunc = step(a)
        if term or trunc:
            env.reset(None)
    return steps / (time.perf_counter() - t0)


def vec(env_id, steps, n, threads, rng):
    venv = vild.make_vec(env_id, n, num_threads=threads, seed=0)
    venv.reset()
    batches = max(1, steps // n)
    actions = rng.uniform(-1, 1, size=(batches, n, venv.single_action_space.shape[0]))
    step = venv.step
    t0 = time.perf_counter()
    for a in actions:
        step(a)
    return batches * n / (time.perf_counter() - t0)


def policy_batch(path, env_id, batch, rounds, repeats=20):
    """Microseconds per batch of greedy actions from vild.Policy (compare `vild bench policy`)."""
    policy = vild.Policy.load(path, env=env_id)
    obs = np.random.default_rng(0).normal(size=(batch, len(vild.make(env_id).spec["obs_low"])))
    us = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(repeats):
            policy(obs)
        us.append((time.perf_counter() - t0) / repeats * 1e6)
    return statistics.median(us)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--env", default="HalfCheetah-v2")
    p.add_argument("--steps", type=int, default=5000)
    p.add_argument("--num-envs", type=int, default=8)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--policy", help="also time greedy actions of this policy file for --batch observations")
    p.add_argument("--batch", type=int, default=256)
    a = p.parse_args()
    if a.policy:
        us = policy_batch(a.policy, a.env, a.batch, 5)
        print(f"python_env.py: {a.policy} on {a.env}, batch {a.batch}: {us:.1f} us per batch ({us / a.batch:.2f} us "
              f"per row), median of 5 rounds")
        return
    rng = np.random.default_rng(0)
    rows = {"1-env (vild.make)": [], "1-env (_vild.Env, no wrapper)": [], f"make_vec {a.num_envs}, 1 thread": [],
            f"make_vec {a.num_envs}, {a.threads} threads": []}
    for _ in range(a.rounds):  # interleaved rounds
        rows["1-env (vild.make)"].append(single(a.env, a.steps, rng))
        rows["1-env (_vild.Env, no wrapper)"].append(raw_core(a.env, a.steps, rng))
        rows[f"make_vec {a.num_envs}, 1 thread"].append(vec(a.env, a.steps, a.num_envs, 1, rng))
        rows[f"make_vec {a.num_envs}, {a.threads} threads"].append(vec(a.env, a.steps, a.num_envs, a.threads, rng))
    print(f"python_env.py: {a.env}, {a.steps} steps x {a.rounds} interleaved rounds (medians, steps/s)")
    for name, v in rows.items():
        print(f"  {name:34s} {statistics.median(v):9.0f}   ({min(v):.0f}-{max(v):.0f})")


if __name__ == "__main__":
    main()
