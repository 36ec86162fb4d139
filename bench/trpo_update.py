#!/usr/bin/python3
"""The TRPO update of `vild bench rl`, written with Python PyTorch (Debian python3-torch 1.13), for timing.

Same networks (17 -> 100 -> 100 -> 6, tanh, state-independent log-std; value 17 -> 100 -> 100 -> 1), the same
batch size (1000), and the same algorithm as src/rl/trpo.cc: value net 3 epochs of Adam at batch 128, then
conjugate gradients (10 iterations) on Fisher-vector products, step scaled to max_kl, and a backtracking line
search. `--fisher analytic` (src/rl/trpo.cc's default, the reference code's Gaussian Fisher J^T diag(1/sigma^2) J / N
+ 2 on the log-std, with J v by the double-backward trick) or `double-backprop` (Hessian of the mean KL, the graph
rebuilt per product as Python TRPO code usually does). Prints the median milliseconds per update.
Usage: /usr/bin/python3 bench/trpo_update.py [--updates 10] [--threads 1] [--fisher analytic|double-backprop]
"""
import argparse
import math

import torch
import torch.nn as nn

from nets import GaussianPolicy, log_prob, median_ms, mlp, random_batches


def kl(m0, s0, m1, s1):
    return (s1 - s0 + (torch.exp(2 * s0) + (m0 - m1) ** 2) / (2 * torch.exp(2 * s1)) - 0.5).sum(-1)


def flat_grad(y, params, **kw):
    return torch.cat([g.reshape(-1) for g in torch.autograd.grad(y, params, **kw)])


def update(policy, value, value_opt, obs, act, adv, returns, fisher, max_kl=0.01, damping=0.1):
    n = obs.shape[0]
    for _ in range(3):  # value net first
        perm = torch.randperm(n)
        for s in range(0, n, 128):
            idx = perm[s:s + 128]
            loss = (value(obs[idx]).squeeze(-1) - returns[idx]).pow(2).mean()
            value_opt.zero_grad()
            loss.backward()
            value_opt.step()
    params = list(policy.parameters())
    with torch.no_grad():
        m_old, s_old = policy(obs)
        lp_old = log_prob(m_old, s_old, act)

    def surrogate():
        m, s = policy(obs)
        ent = (s + 0.5 + 0.5 * math.log(2 * math.pi)).sum(-1).mean()
        return (torch.exp(log_prob(m, s, act) - lp_old) * adv).mean() + 1e-4 * ent

    def fvp_double_backprop(v):
        m, s = policy(obs)
        k = kl(m.detach(), s.detach(), m, s).mean()
        g = flat_grad(k, params, create_graph=True, retain_graph=True)
        return flat_grad((g * v).sum(), params) + damping * v

    # Analytic: one forward pass for all products; J v by the double-backward trick, then J^T (w) by backprop.
    mean, log_std = policy(obs)
    mean_params = [q for q in params if q is not policy.log_std]
    weight = torch.exp(-2 * log_std).detach() / n
    u = torch.zeros_like(mean, requires_grad=True)
    jt_u = torch.autograd.grad(mean, mean_params, u, create_graph=True)

    def fvp_analytic(v):
        pieces, offset = [], 0
        for q in params:
            pieces.append(v[offset:offset + q.numel()].view_as(q))
            offset += q.numel()
        v_mean = [pc for pc, q in zip(pieces, params) if q is not policy.log_std]
        jv = torch.autograd.grad(jt_u, u, v_mean, retain_graph=True)[0]
        jt_w = iter(torch.autograd.grad(mean, mean_params, jv * weight, retain_graph=True))
        out = [2 * pc if q is policy.log_std else next(jt_w) for pc, q in zip(pieces, params)]
        return torch.cat([o.reshape(-1) for o in out]) + damping * v

    fvp = fvp_analytic if fisher == "analytic" else fvp_double_backprop

    loss = surrogate()
    g = flat_grad(loss, params)
    x = torch.zeros_like(g)
    r, p = g.clone(), g.clone()
    rr = r.dot(r)
    for _ in range(10):
        if rr < 1e-10:
            break
        ap = fvp(p)
        alpha = rr / p.dot(ap)
        x += alpha * p
        r -= alpha * ap
        rr_new = r.dot(r)
        p = r + rr_new / rr * p
        rr = rr_new
    shs = 0.5 * x.dot(fvp(x))
    full = x * torch.sqrt(max_kl / shs)
    expected = g.dot(full)
    old = torch.cat([q.detach().reshape(-1) for q in params])
    with torch.no_grad():
        before = loss.item()
        for k in range(10):
            frac = 0.5 ** k
            offset = 0
            new = old + frac * full
            for q in params:
                q.copy_(new[offset:offset + q.numel()].view_as(q))
                offset += q.numel()
            actual = surrogate().item() - before
            m, s = policy(obs)
            step_kl = kl(m_old, s_old, m, s).mean().item()
            if actual > 0 and actual / (expected.item() * frac) > 0.1 and step_kl <= 1.5 * max_kl:
                break


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--updates", type=int, default=10)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--fisher", choices=["analytic", "double-backprop"], default="analytic")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    obs_dim, act_dim, n = 17, 6, 1000
    policy, value = GaussianPolicy(obs_dim, act_dim), mlp(obs_dim, 1, nn.Tanh)
    value_opt = torch.optim.Adam(value.parameters(), lr=3e-4)
    data = random_batches(policy, args.updates + 1, n, obs_dim)
    ms = median_ms(lambda i: update(policy, value, value_opt, *data[i], args.fisher), args.updates)
    print(f"python pytorch {torch.__version__} TRPO update (batch {n}, {args.threads} thread, "
          f"{args.fisher} Fisher): "
          f"median {ms:.2f} ms over {args.updates} updates")


if __name__ == "__main__":
    main()
