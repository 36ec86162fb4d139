#!/usr/bin/python3
"""Issue 36: how much HalfCheetah's one-step dynamics move under each MuJoCo physics variant.

Records transitions with the default physics (the shipped expert's mean action plus Gaussian noise of each
--noise level, one 1000-step episode per level, everything in float64: the shipped datasets store float32,
which alone gives a replay error of 4e-8), then replays every transition one step at a time under each variant:
the state is set from the recorded observation (qpos = (0, obs[0:8]), qvel = obs[8:17]; root x is not observed
and does not enter the dynamics), the recorded action is applied for frame_skip substeps, and the result is
compared with the recorded next observation. This is the check environments.md §1.5 ran on VILD's MuJoCo 1.50
files (HalfCheetah with the legacy inertia: median 4e-14, 90th percentile 1e-4, max 1.8e-3), so a variant's error
profile can be set beside the 1.50 one.

The solver's warm start (qacc_warmstart) is part of the state but not of an observation. Three ways to supply it:
  true     the recorded one (what the engine had; the default variant then replays exactly);
  zero     qacc_warmstart = 0 before every transition;
  chained  the warm start left by replaying the episode's previous transition (a sequential replay, as a
           simulator replaying a file would do); the first transition of each episode is left out.

The error of a transition is max_i |next_i - recorded_i| / max(1, max_i |recorded_i|), over the 17 observation
entries. Needs the vild Python module (build with VILD_PYTHON=ON; PYTHONPATH=build/python).

  scripts/diagnostics/physics_replay.py [--expert experts/trpo_HalfCheetah-v2_seed1.pt] [--noise 0.01 0.3 0.6 1.0]
      [--seed 1] [--variants V ...]
"""
import argparse
import sys

import numpy as np

import vild

DEFAULT_VARIANTS = [
    "",  # the model's own settings (Euler, Newton, 100 iterations, tolerance 1e-8, warm start on)
    "warmstart=off",
    "tolerance=1e-6",
    "tolerance=1e-4",
    "tolerance=0",
    "iterations=10",
    "iterations=3",
    "solver=cg",
    "solver=pgs",
    "solver=pgs,iterations=50",
    "integrator=rk4",
    "integrator=implicit",
    "inertia=modern",  # not an mjOption: the 2.2.2 capsule inertia, for scale (§1.5: median 1e-2 on 1.50 data)
]


NQ, NV, NU = 9, 9, 6
WARM = slice(1 + NQ + NV, 1 + NQ + 2 * NV)  # qacc_warmstart in the physics state (na = 0)


def record(expert, noise, seed):
    """One episode per noise level under the default physics: (obs, action, next_obs, warm start) per step."""
    env = vild.make("HalfCheetah-v2")
    policy = vild.Policy.load(expert, "HalfCheetah-v2", seed=seed)
    rng = np.random.default_rng(seed)
    episodes = []
    for i, sigma in enumerate(noise):
        obs, _ = env.reset(seed=seed * 1000 + i)
        rows = []
        for _ in range(1000):
            warm = np.asarray(env.get_state().physics[WARM])
            action = np.asarray(policy(obs), dtype=np.float64) + sigma * rng.standard_normal(NU)
            nxt, _, terminated, truncated, _ = env.step(action)
            rows.append((obs, action, nxt, warm))
            obs = nxt
            if terminated or truncated:
                break
        episodes.append(rows)
    return episodes


def replay(env, rows, warm_mode):
    """Relative errors of one episode's transitions."""
    state = env.get_state()
    errors = []
    carried = np.zeros(NV)
    for t, (obs, action, nxt, warm) in enumerate(rows):
        w = {"true": warm, "zero": np.zeros(NV), "chained": carried}[warm_mode]
        state.physics = np.concatenate([[0.0, 0.0], obs[:8], obs[8:17], w, action, [0.0]]).tolist()
        state.needs_reset = False
        env.set_state(state)
        out, _, _, _, _ = env.step(action)
        carried = np.asarray(env.get_state().physics[WARM])
        if warm_mode == "chained" and t == 0:
            continue
        errors.append(float(np.max(np.abs(out - nxt))) / max(1.0, float(np.max(np.abs(nxt)))))
    return errors


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--expert", default="experts/trpo_HalfCheetah-v2_seed1.pt")
    p.add_argument("--noise", type=float, nargs="+", default=[0.01, 0.3, 0.6, 1.0])
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--variants", nargs="*", default=DEFAULT_VARIANTS,
                   help="physics strings (vild's physics key), or inertia=modern; '' is the default")
    args = p.parse_args()

    episodes = record(args.expert, args.noise, args.seed)
    n = sum(len(e) for e in episodes)
    print(f"{n} transitions recorded with the default physics ({args.expert}, noise {args.noise}, seed {args.seed})\n")
    print("| variant | warm start | median | p90 | p99 | max | exact (< 1e-12) |")
    print("|---|---|---|---|---|---|---|")
    for v in args.variants:
        inertia, physics = ("modern", "") if v == "inertia=modern" else ("legacy", v)
        env = vild.make("HalfCheetah-v2", inertia=inertia, physics=physics)
        env.reset(seed=0)
        for warm in ("true", "zero", "chained"):
            a = np.asarray([x for rows in episodes for x in replay(env, rows, warm)])
            print(f"| {v or 'default'} | {warm} | {np.median(a):.1e} | {np.quantile(a, 0.9):.1e} | "
                  f"{np.quantile(a, 0.99):.1e} | {a.max():.1e} | {np.mean(a < 1e-12):.2f} |")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
