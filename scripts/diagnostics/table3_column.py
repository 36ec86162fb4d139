#!/usr/bin/env python3
"""One column of the paper's Table 3 from run directories: per method the paper's score (each run's mean of its
last 100 evaluations, then mean ± standard error over seeds), the wall time, and a two-sample t-test (Welch) of
VILD's per-seed scores against the method's, at the paper's 1 % level. Until `vild table` (issue 33) exists.

usage: table3_column.py --vild 4246,4165,... RUN_DIR...   (run directories named <anything>_<method>_s<seed>)
"""
import argparse
import csv
import math
import os
import re
import statistics


def betacf(a, b, x):
    # Continued fraction of the incomplete beta function (Numerical Recipes, 6.4).
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
    h = d
    for m in range(1, 300):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
        c = 1.0 + aa / c if abs(1.0 + aa / c) > 1e-300 else 1e-300
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
        c = 1.0 + aa / c if abs(1.0 + aa / c) > 1e-300 else 1e-300
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < 1e-12:
            break
    return h


def betainc(a, b, x):
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    lbeta = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log(1.0 - x)
    if x < (a + 1.0) / (a + b + 2.0):
        return math.exp(lbeta) * betacf(a, b, x) / a
    return 1.0 - math.exp(lbeta) * betacf(b, a, 1.0 - x) / b


def welch(x, y):
    """Two-sided p-value of Welch's t-test."""
    mx, my = statistics.mean(x), statistics.mean(y)
    vx, vy = statistics.variance(x) / len(x), statistics.variance(y) / len(y)
    t = (mx - my) / math.sqrt(vx + vy)
    df = (vx + vy) ** 2 / (vx ** 2 / (len(x) - 1) + vy ** 2 / (len(y) - 1))
    return t, df, betainc(df / 2.0, 0.5, df / (df + t * t))


def last100(run):
    rows = list(csv.DictReader(open(os.path.join(run, "progress.csv"))))
    evals = [float(r["eval/mean_reward"]) for r in rows if r.get("eval/mean_reward")]
    best_ctx = None
    ctx = sorted((k for k in rows[0] if k.startswith("eval/context_")), key=lambda k: int(k.split("_")[-1]))
    if ctx:
        best_ctx = max(statistics.mean([float(r[k]) for r in rows if r.get(k)][-100:]) for k in ctx)
    return statistics.mean(evals[-100:]), float(rows[-1]["time/time_elapsed"]), int(rows[-1]["time/total_timesteps"]), best_ctx


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vild", required=True, help="VILD's per-seed scores, comma-separated")
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    vild = [float(v) for v in a.vild.split(",")]
    by_method = {}
    for run in a.runs:
        m = re.search(r"_([a-z]+)_s(\d+)$", run.rstrip("/"))
        if not m or not os.path.exists(os.path.join(run, "report.json")):
            continue
        by_method.setdefault(m.group(1), []).append((int(m.group(2)), *last100(run)))
    print("| method | seeds | per-seed last-100 | score (mean ± SE) | best context | wall time per run | VILD better at 1 %? (Welch p) |")
    print("|---|---|---|---|---|---|---|")
    for method, runs in sorted(by_method.items()):
        runs.sort()
        scores = [r[1] for r in runs]
        se = statistics.stdev(scores) / math.sqrt(len(scores)) if len(scores) > 1 else float("nan")
        bc = [r[4] for r in runs if r[4] is not None]
        best = f"{statistics.mean(bc):.0f}" + (f" ± {statistics.stdev(bc) / math.sqrt(len(bc)):.0f}" if len(bc) > 1 else "") if bc else "-"
        wall = statistics.median(r[2] for r in runs) / 60
        if len(scores) > 1:
            t, df, p = welch(vild, scores)
            verdict = f"{'yes' if p < 0.01 and t > 0 else 'no'} (p = {p:.1e})"
        else:
            verdict = "- (one seed)"
        print(f"| {method} | {','.join(str(r[0]) for r in runs)} | {', '.join(f'{s:.0f}' for s in scores)} | "
              f"{statistics.mean(scores):.0f}" + (f" ± {se:.0f}" if len(scores) > 1 else "") +
              f" | {best} | {wall:.1f} min | {verdict} |")


if __name__ == "__main__":
    main()
