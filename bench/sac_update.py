#!/usr/bin/python3
"""The SAC update of `vild bench rl`, written with Python PyTorch (Debian python3-torch 1.13), for timing.

Same networks and update as src/rl/sac.cc on Humanoid-v2 shapes (376-d states, 17-d actions): 2 x 100 relu
trunk with tanh-bounded mean and clamped log-std heads, squashed samples with the tanh correction; twin Q
nets 2 x 100 relu on (s, a); target policy and target critic; batch 256 with antithetic (+eps, -eps) pairs in
the soft target and the actor loss; Q1-only actor loss with the 0.001 L2 term; learned entropy coefficient;
Polyak averaging tau 0.005. Random replay data of the same shapes. Prints the median ms per update.
Usage: /usr/bin/python3 bench/sac_update.py [--updates 200] [--threads 1]
"""
import argparse
import copy

import torch
import torch.nn as nn

from nets import HALF_LOG_2PI, median_ms, mlp

class Policy(nn.Module):
    def __init__(self, obs_dim, act_dim):
        super().__init__()
        self.trunk = nn.Sequential(nn.Linear(obs_dim, 100), nn.ReLU(), nn.Linear(100, 100), nn.ReLU())
        self.mean, self.log_std = nn.Linear(100, act_dim), nn.Linear(100, act_dim)
        with torch.no_grad():
            for head in (self.mean, self.log_std):
                head.weight.mul_(0.1)
                head.bias.zero_()

    def sample(self, obs, eps):
        h = self.trunk(obs)
        mean, log_std = torch.tanh(self.mean(h)), self.log_std(h).clamp(-20, 2)
        raw = mean + torch.exp(log_std) * eps
        action = torch.tanh(raw)
        lp = (-0.5 * ((raw - mean) * torch.exp(-log_std)) ** 2 - log_std - HALF_LOG_2PI).sum(-1)
        return action, lp - torch.log(1 - action.pow(2) + 1e-8).sum(-1), mean, log_std


class TwinQ(nn.Module):
    def __init__(self, obs_dim, act_dim):
        super().__init__()
        self.q1, self.q2 = mlp(obs_dim + act_dim, 1, nn.ReLU), mlp(obs_dim + act_dim, 1, nn.ReLU)

    def forward(self, obs, act):
        x = torch.cat([obs, act], -1)
        return self.q1(x).squeeze(-1), self.q2(x).squeeze(-1)


def soft_update(target, source, tau):
    with torch.no_grad():
        for t, s in zip(target.parameters(), source.parameters()):
            t.mul_(1 - tau).add_(s, alpha=tau)


class Sac:
    def __init__(self, obs_dim, act_dim):
        self.act_dim = act_dim
        self.policy, self.critic = Policy(obs_dim, act_dim), TwinQ(obs_dim, act_dim)
        self.target_policy, self.target_critic = copy.deepcopy(self.policy), copy.deepcopy(self.critic)
        for p in list(self.target_policy.parameters()) + list(self.target_critic.parameters()):
            p.requires_grad_(False)
        self.log_alpha = torch.zeros(1, requires_grad=True)
        self.actor_opt = torch.optim.Adam(self.policy.parameters(), lr=3e-4)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=3e-4)
        self.alpha_opt = torch.optim.Adam([self.log_alpha], lr=3e-4)

    def noise(self, b):
        eps = torch.randn(b, self.act_dim)
        return torch.cat([eps, -eps])

    def update(self, obs, act, rew, next_obs, mask, gamma=0.99, tau=0.005):
        b = obs.shape[0]
        alpha = self.log_alpha.exp().item()
        with torch.no_grad():
            nxt = torch.cat([next_obs, next_obs])
            a2, lp2, _, _ = self.target_policy.sample(nxt, self.noise(b))
            q1n, q2n = self.target_critic(nxt, a2)
            target = torch.cat([rew, rew]) + gamma * torch.cat([mask, mask]) * (torch.min(q1n, q2n) - alpha * lp2)
        q1, q2 = self.critic(obs, act)
        critic_loss = nn.functional.mse_loss(torch.cat([q1, q1]), target) + \
            nn.functional.mse_loss(torch.cat([q2, q2]), target)
        self.critic_opt.zero_grad()
        critic_loss.backward()
        self.critic_opt.step()
        soft_update(self.target_critic, self.critic, tau)

        obs2 = torch.cat([obs, obs])
        for p in self.critic.parameters():
            p.requires_grad_(False)
        a, lp, mean, log_std = self.policy.sample(obs2, self.noise(b))
        q1_pi, _ = self.critic(obs2, a)
        l2 = mean.pow(2).mean() + log_std.pow(2).mean()
        actor_loss = -(q1_pi - alpha * lp).mean() + 0.001 * l2
        self.actor_opt.zero_grad()
        actor_loss.backward()
        self.actor_opt.step()
        for p in self.critic.parameters():
            p.requires_grad_(True)
        soft_update(self.target_policy, self.policy, tau)

        alpha_loss = -(self.log_alpha * (lp.detach() - self.act_dim)).mean()
        self.alpha_opt.zero_grad()
        alpha_loss.backward()
        self.alpha_opt.step()
        return critic_loss.item(), actor_loss.item(), alpha_loss.item(), q1.mean().item(), lp.mean().item()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--updates", type=int, default=200)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    obs_dim, act_dim, b, replay = 376, 17, 256, 2000
    sac = Sac(obs_dim, act_dim)
    data = (torch.randn(replay, obs_dim), torch.rand(replay, act_dim) * 2 - 1, torch.randn(replay),
            torch.randn(replay, obs_dim), torch.ones(replay))
    batches = []
    for _ in range(args.updates + 10):  # sampling is not timed (the C++ bench reports it apart)
        idx = torch.randint(replay, (b,))
        batches.append([x[idx] for x in data])
    ms = median_ms(lambda i: sac.update(*batches[i]), args.updates, warmup=10)
    print(f"python pytorch {torch.__version__} SAC update (Humanoid shapes, batch {b} + antithetic pairs, "
          f"{args.threads} thread): median {ms:.2f} ms over {args.updates} updates")

if __name__ == "__main__":
    main()
