#!/usr/bin/env python3
"""Replay VILD-TRPO Pendulum-v0 runs from their checkpoint.pt files (docs/benchmarks.md, Pendulum seeds 8-11).

Needs Debian's python3-torch (reads the LibTorch archives). For each policy run: its true return over the same
200 starts (gym v0 dynamics, 200 steps, greedy actions), the sum of the *reward run's* learned reward
softplus(d(s, a)) along those trajectories, the share of upright steps (|angle| < 0.5) and how saturated the
tanh-bounded policy mean is along them (|pre-tanh| > 3). A run with `policy_mean: linear` in its config.yaml acts
with the net's output itself; its "pre-tanh" figures are then that output (the env clips beyond 1).

  python3 scripts/diagnostics/pendulum_replay.py --reward runs/pend_s2 runs/pend_s2 runs/pend_s9
"""
import argparse
import math

import torch

POLICY = "agent.algorithm.policy.mean."
REWARD = "hooks.vild.reward_net.net."


def load(run):
    return dict(torch.jit.load(run + "/checkpoint.pt").named_parameters())


def tanh_mean(run):  # the run's policy_mean from its config.yaml (absent before the key existed: tanh)
    try:
        with open(run + "/config.yaml") as f:
            return not any(line.split("#")[0].split() == ["policy_mean:", "linear"] for line in f)
    except FileNotFoundError:
        return True


def mlp(p, prefix, x):  # 2 x 100 tanh trunk, linear output: (B, in) -> (B, out)
    h = torch.tanh(x @ p[prefix + "hidden.0.weight"].T + p[prefix + "hidden.0.bias"])
    h = torch.tanh(h @ p[prefix + "hidden.1.weight"].T + p[prefix + "hidden.1.bias"])
    return h @ p[prefix + "output.weight"].T + p[prefix + "output.bias"]


def replay(policy, reward, starts, squash=True, steps=200):
    theta, theta_dot = starts[0].clone(), starts[1].clone()  # (B), (B)
    true_return = torch.zeros_like(theta)
    learned = torch.zeros_like(theta)
    upright = torch.zeros_like(theta)
    pre_tanh = []
    for _ in range(steps):
        obs = torch.stack([torch.cos(theta), torch.sin(theta), theta_dot], 1).float()  # (B, 3)
        pre = mlp(policy, POLICY, obs)                                                 # (B, 1)
        a = torch.tanh(pre) if squash else pre                                         # (B, 1) policy units
        u = torch.clamp(2.0 * a.squeeze(1).double(), -2.0, 2.0)                         # VILD's x2 action scale
        angle = (theta + math.pi) % (2 * math.pi) - math.pi
        true_return -= angle**2 + 0.1 * theta_dot**2 + 0.001 * u**2
        learned += torch.nn.functional.softplus(mlp(reward, REWARD, torch.cat([obs, a], 1))).squeeze(1).double()
        upright += (angle.abs() < 0.5).double()
        pre_tanh.append(pre.squeeze(1))
        theta_dot = theta_dot + (-15.0 * torch.sin(theta + math.pi) + 3.0 * u) * 0.05  # g = 10, m = l = 1
        theta = theta + theta_dot * 0.05                                                # v0: unclipped velocity
        theta_dot = torch.clamp(theta_dot, -8.0, 8.0)
    pre_tanh = torch.cat(pre_tanh).abs()
    return true_return.mean(), learned.mean(), upright.mean() / steps, pre_tanh.median(), (pre_tanh > 3).double().mean()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reward", required=True, help="run directory whose learned reward is replayed")
    parser.add_argument("--starts", type=int, default=200)
    parser.add_argument("policies", nargs="+", help="run directories whose final policies are replayed")
    args = parser.parse_args()
    torch.set_grad_enabled(False)
    g = torch.Generator().manual_seed(0)
    starts = ((torch.rand(args.starts, generator=g, dtype=torch.float64) * 2 - 1) * math.pi,
              torch.rand(args.starts, generator=g, dtype=torch.float64) * 2 - 1)
    reward = load(args.reward)
    for run in args.policies:
        ret, learned, up, median_pre, saturated = replay(load(run), reward, starts, tanh_mean(run))
        print(f"{run}: true return {ret:.1f}, learned reward of {args.reward} {learned:.2f}, upright {up:.2f}, "
              f"median |pre-tanh| {median_pre:.2f}, |pre-tanh| > 3 {saturated:.3f}")


if __name__ == "__main__":
    main()
