#!/usr/bin/python3
"""The PPO epoch of `vild bench rl`, written with Python PyTorch (Debian python3-torch 1.13), for timing.

Same networks as src/rl/ppo.cc (17 -> 100 -> 100 -> 6, relu, tanh-bounded mean, state-independent log-std;
a separate relu value net 17 -> 100 -> 100 -> 1), the same 1000-step batch and the same epoch: one Adam step
on the clipped surrogate (clip 0.2, entropy 1e-4) over the whole batch, one Adam step on the value MSE, the
approximate KL that decides the early stop (read from the next epoch's forward pass, as the C++ does), and
the logged metrics of the last epoch. The number of epochs an update runs depends on the data (KL early
stop), so the comparison is per epoch. Prints the median ms per epoch.
Usage: /usr/bin/python3 bench/ppo_update.py [--updates 10] [--epochs 20] [--threads 1]
"""
import argparse

import torch
import torch.nn as nn

from nets import HALF_LOG_2PI, GaussianPolicy, log_prob, median_ms, mlp, random_batches

def epochs(policy, value, policy_opt, value_opt, obs, act, adv, returns, count, clip=0.2):
    with torch.no_grad():
        old = log_prob(*policy(obs), act)
    for epoch in range(count):
        m, s = policy(obs)
        lp = log_prob(m, s, act)
        if epoch > 0:  # the previous step's KL from this forward pass (the early stop; never stops here)
            _ = (old - lp.detach()).mean().item()
        ratio = torch.exp(lp - old)
        entropy = (s + 0.5 + HALF_LOG_2PI).sum(-1).mean()
        loss = -torch.min(ratio * adv, ratio.clamp(1 - clip, 1 + clip) * adv).mean() - 1e-4 * entropy
        policy_opt.zero_grad()
        loss.backward()
        policy_opt.step()
        value_loss = (value(obs).squeeze(-1) - returns).pow(2).mean()
        value_opt.zero_grad()
        value_loss.backward()
        value_opt.step()
    with torch.no_grad():
        _ = (old - log_prob(*policy(obs), act)).mean().item()  # the last step's KL
    _ = (loss.item(), value_loss.item(), entropy.item(), ((ratio.detach() - 1).abs() > clip).float().mean().item())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--updates", type=int, default=10)
    ap.add_argument("--epochs", type=int, default=20)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    obs_dim, act_dim, n = 17, 6, 1000
    policy, value = GaussianPolicy(obs_dim, act_dim, nn.ReLU), mlp(obs_dim, 1, nn.ReLU)
    policy_opt = torch.optim.Adam(policy.parameters(), lr=3e-4)
    value_opt = torch.optim.Adam(value.parameters(), lr=3e-4)

    data = random_batches(policy, args.updates + 1, n, obs_dim)
    ms = median_ms(lambda i: epochs(policy, value, policy_opt, value_opt, *data[i], args.epochs), args.updates,
                   per=args.epochs)
    print(f"python pytorch {torch.__version__} PPO epoch (batch {n}, {args.threads} thread): "
          f"median {ms:.3f} ms per epoch over {args.updates} updates of {args.epochs} epochs")

if __name__ == "__main__":
    main()
