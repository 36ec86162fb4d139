#!/usr/bin/python3
"""Issue 36's measure of HalfCheetah's failure to get up: the fraction of seeds whose mean evaluation return in
the last WINDOW steps up to AT is still below THRESHOLD, with a Wilson 95 % interval.

Runs come from a sweep (or any folder of run directories), e.g. twelve seeds at a scaled 1M-step budget:

  vild sweep --env HalfCheetah-v2 --noise gaussian --method vild --seeds 1-12 --steps 1M --jobs 2 \
      --threads-per-job 1 --out runs/rollover
  scripts/diagnostics/rollover_rate.py runs/rollover [--at 1000000] [--window 50000] [--threshold 1000]

--early adds, per seed, what the learner looked like early on (the issue's candidates: the policy's std, the first
iterations' KL, the learned reward's scale), each the mean of the logged rows within 25k steps of the point.
"""
import argparse
import csv
import math
import os
import sys


def runs_under(path):
    for root, dirs, files in os.walk(path):
        dirs.sort()
        if "progress.csv" in files and "config.yaml" in files:
            yield root


def window_mean(run, at, window):
    vals = []
    with open(os.path.join(run, "progress.csv")) as f:
        for row in csv.DictReader(f):
            if row.get("eval/mean_reward", "") == "":
                continue
            step = float(row["time/total_timesteps"])
            if at - window < step <= at:
                vals.append(float(row["eval/mean_reward"]))
    return (sum(vals) / len(vals), len(vals)) if vals else (float("nan"), 0)


EARLY = [("std@50k", 50000, "train/std"), ("std@200k", 200000, "train/std"), ("std@500k", 500000, "train/std"),
         ("KL@50k", 50000, "train/approx_kl"), ("agent r@50k", 50000, "vild/agent_reward"),
         ("demo r@50k", 50000, "vild/demo_reward"), ("max r@50k", 50000, "vild/rl_reward_max")]


def early_stats(run):
    with open(os.path.join(run, "progress.csv")) as f:
        rows = list(csv.DictReader(f))
    out = []
    for _, step, key in EARLY:
        vals = [float(r[key]) for r in rows
                if r.get(key, "") != "" and abs(float(r["time/total_timesteps"]) - step) <= 25000]
        out.append(sum(vals) / len(vals) if vals else float("nan"))
    return out


def wilson(k, n, z=1.959964):
    if n == 0:
        return float("nan"), float("nan")
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("paths", nargs="+")
    ap.add_argument("--at", type=float, default=1e6)
    ap.add_argument("--window", type=float, default=5e4)
    ap.add_argument("--threshold", type=float, default=1000.0)
    ap.add_argument("--early", action="store_true", help="also print each seed's early learner statistics")
    a = ap.parse_args()
    runs = sorted({r for p in a.paths for r in runs_under(p)})
    rows, below = [], 0
    for r in runs:
        m, n = window_mean(r, a.at, a.window)
        if n == 0:
            print(f"{r}: no evaluation in ({a.at - a.window:.0f}, {a.at:.0f}]: not counted", file=sys.stderr)
            continue
        rows.append((r, m, n))
        below += m < a.threshold
    for r, m, n in rows:
        print(f"{r:60s} {m:9.1f}  ({n} evaluations){'  <- below' if m < a.threshold else ''}")
    if a.early:
        print("\n| run | " + " | ".join(name for name, _, _ in EARLY) + " | at " + f"{a.at:.0f} |")
        print("|---" * (len(EARLY) + 2) + "|")
        for r, m, _ in rows:
            print(f"| {os.path.basename(r)} | " + " | ".join(f"{v:.3f}" for v in early_stats(r)) + f" | {m:.0f} |")
    lo, hi = wilson(below, len(rows))
    print(f"{below} of {len(rows)} seeds below {a.threshold:.0f} at {a.at:.0f} steps (mean of the evaluations in the "
          f"last {a.window:.0f} steps): {below / max(1, len(rows)):.3f}, Wilson 95 % interval [{lo:.3f}, {hi:.3f}]")


if __name__ == "__main__":
    main()
