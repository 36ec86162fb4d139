"""The networks and timing loop shared by the Python reference scripts in this folder (src/nn's shapes)."""
import math
import time

import torch
import torch.nn as nn

HALF_LOG_2PI = 0.5 * math.log(2 * math.pi)


def mlp(i, o, act=nn.Tanh, scale=0.1):
    """i -> 100 -> 100 -> o with the output layer scaled by 0.1 and a zero bias, as src/nn/mlp.cc."""
    net = nn.Sequential(nn.Linear(i, 100), act(), nn.Linear(100, 100), act(), nn.Linear(100, o))
    with torch.no_grad():
        net[-1].weight.mul_(scale)
        net[-1].bias.zero_()
    return net


class GaussianPolicy(nn.Module):
    """tanh-bounded mean and a state-independent log-std clamped to [-20, 2] (TRPO, PPO)."""

    def __init__(self, obs_dim, act_dim, act=nn.Tanh):
        super().__init__()
        self.log_std = nn.Parameter(torch.zeros(1, act_dim))
        self.mean = mlp(obs_dim, act_dim, act)

    def forward(self, obs):
        mean = torch.tanh(self.mean(obs))
        return mean, self.log_std.clamp(-20, 2).expand_as(mean)


def log_prob(mean, log_std, a):
    return (-0.5 * ((a - mean) * torch.exp(-log_std)) ** 2 - log_std - HALF_LOG_2PI).sum(-1)


def random_batches(policy, count, rows, obs_dim):
    """`count` on-policy-shaped batches (obs, the policy's sampled actions, advantages, returns), drawn before timing."""
    out = []
    for _ in range(count):
        obs = torch.randn(rows, obs_dim)
        with torch.no_grad():
            m, s = policy(obs)
            act = m + torch.exp(s) * torch.randn_like(m)
        out.append((obs, act, torch.randn(rows), torch.randn(rows)))
    return out


def median_ms(run, repeats, warmup=1, per=1):
    """Median wall milliseconds of run(i) over `repeats` calls after `warmup` untimed ones, divided by `per`."""
    times = []
    for i in range(warmup + repeats):
        t0 = time.perf_counter()
        run(i)
        if i >= warmup:
            times.append(1e3 * (time.perf_counter() - t0) / per)
    times.sort()
    return times[len(times) // 2]
