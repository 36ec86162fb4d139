"""vild: imitation learning from demonstrations of diverse quality (VILD, ICML 2020), with a C++ core.

Environments with the Gymnasium API shape, vectorised envs that step in C++ without a Python loop, the native
dataset format, and trained policies. `import vild` works from the build tree with PYTHONPATH=<build>/python.
"""
import numpy as _np

from . import _vild
from . import data  # noqa: F401  (vild.data.load / vild.data.save)

__all__ = ["Box", "Env", "VecEnv", "Policy", "make", "make_vec", "env_ids", "seed_for", "train", "data"]


class Box:
    """A box space: low, high and shape, float64 (gymnasium.spaces.Box's fields)."""

    def __init__(self, low, high):
        self.low = _np.asarray(low, dtype=_np.float64)
        self.high = _np.asarray(high, dtype=_np.float64)
        self.shape = self.low.shape
        self.dtype = _np.dtype(_np.float64)

    def sample(self, rng=None):
        rng = rng or _np.random.default_rng()
        low = _np.where(_np.isfinite(self.low), self.low, -1.0)
        high = _np.where(_np.isfinite(self.high), self.high, 1.0)
        return rng.uniform(low, high)

    def contains(self, x):
        x = _np.asarray(x)
        return x.shape == self.shape and bool(_np.all(x >= self.low) and _np.all(x <= self.high))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, float64)"


def seed_for(seed, index):
    """The seed of env `index` of a VecEnv made with `seed` (so a single env can replay one of its rows)."""
    return _vild.seed_for(seed, index)


def env_ids():
    """The registered env ids."""
    return list(_vild.env_ids())


class Env:
    """One environment: reset(seed=None) -> (obs, info); step(action) -> (obs, reward, terminated, truncated, info)."""

    def __init__(self, env_id, seed=None, inertia="legacy", physics=""):
        self._env = _vild.Env(env_id, inertia, physics)
        spec = self._env.spec
        self.spec = spec
        self.observation_space = Box(spec["obs_low"], spec["obs_high"])
        self.action_space = Box(spec["act_low"], spec["act_high"])
        self._seed = seed

    def reset(self, *, seed=None, options=None):
        if seed is None and self._seed is not None:  # the seed given to make() applies to the first reset
            seed, self._seed = self._seed, None
        return self._env.reset(seed), {}

    def step(self, action):
        obs, reward, terminated, truncated = self._env.step(action)
        return obs, reward, terminated, truncated, {}

    def get_state(self):
        return self._env.get_state()

    def set_state(self, state):
        self._env.set_state(state)

    def close(self):
        pass


class VecEnv:
    """N envs stepped together in C++ (auto-reset; env i seeded with SeedFor(seed, i) at every reset).

    reset() -> (obs (N, obs_dim), info); step(actions (N, act_dim)) -> (obs, rewards, terminated, truncated, info),
    info holding "final_observation" (N, obs_dim) and its mask "_final_observation", "episode_return" and
    "episode_length" where an episode ended.
    """

    def __init__(self, env_id, num_envs, num_threads=1, seed=0, inertia="legacy", physics=""):
        self._vec = _vild.VecEnv(env_id, num_envs, num_threads, seed, inertia, physics)
        spec = self._vec.spec
        self.spec = spec
        self.num_envs = num_envs
        self.single_observation_space = Box(spec["obs_low"], spec["obs_high"])
        self.single_action_space = Box(spec["act_low"], spec["act_high"])

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            raise ValueError("VecEnv.reset: the seed is fixed at construction (make_vec(..., seed=S))")
        return self._vec.reset(), {}

    def step(self, actions):
        return self._vec.step(actions)

    def close(self):
        pass


def make(env_id, seed=None, inertia="legacy", physics=""):
    """vild.make("HalfCheetah-v2", seed=0): one env (the gym v2 tasks as MuJoCo 1.50 ran them). physics selects
    MuJoCo variants ("solver=pgs,iterations=20"; keys integrator, solver, iterations, tolerance, warmstart)."""
    return Env(env_id, seed=seed, inertia=inertia, physics=physics)


def make_vec(env_id, num_envs, num_threads=1, seed=0, inertia="legacy", physics=""):
    """vild.make_vec("HalfCheetah-v2", 8, num_threads=2): N envs stepped together in C++."""
    return VecEnv(env_id, num_envs, num_threads=num_threads, seed=seed, inertia=inertia, physics=physics)


def train(algo, env, demos=None, steps=None, seed=0, out=None, rl=None, config=None, resume=None, threads=1,
          progress=None, **overrides):
    """Train as `vild train` does (the same code path, the same run directory): algo is an imitation method
    (vild, gail, airl, meirl, vail, infogail, bc, bcd, coteaching) or "rl" for plain RL on the env reward (`vild rl`,
    rl= trpo | ppo | sac). Config keys as keyword arguments: vild.train("vild", "Pendulum-v0", demos=..., steps=5000,
    out="runs/p", eval_every=1000) or, for dotted keys, overrides={"vild.importance_sampling": "none"}.
    progress(info) is called after each logged row (steps, total_steps, fps, elapsed_s, last_eval_return).
    Returns report.json's contents and the run directory."""
    extra = overrides.pop("overrides", {}) if "overrides" in overrides else {}
    pairs = [f"{k}={_value(v)}" for k, v in {**overrides, **extra}.items()]
    return _vild.train(algo or "", env or "", str(demos or ""), int(steps or 0), int(seed), str(out or ""), rl or "", pairs,
                       str(config or ""), str(resume or ""), int(threads), progress)


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(str(x) for x in v) + "]"
    return str(v)


class Policy:
    """A trained policy file (policy.pt / best_model.pt of `vild rl` or `vild train`) for its env.

    policy(obs, deterministic=True): obs (B, obs_dim) or (obs_dim,) -> actions in env units.
    """

    def __init__(self, core):
        self._p = core
        self.env_id = core.env_id

    @classmethod
    def load(cls, path, env, seed=0):
        return cls(_vild.Policy(str(path), env, seed))

    def __call__(self, obs, deterministic=True):
        return self._p(obs, deterministic)
