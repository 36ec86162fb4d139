#!/bin/bash
# `vild score`: the paper's score from progress.csv files written here. Run by CTest with the vild binary.
set -euo pipefail
vild="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Run a: 150 evaluations returning 1..150 (last 100: 51..150, mean 100.5); a training row without eval between.
# Run b: 150 evaluations returning 101..250 (mean of the last 100: 200.5).
for run in a b; do
  mkdir -p "$tmp/$run"
  off=0; [ "$run" = b ] && off=100
  { echo "time/total_timesteps,rollout/ep_rew_mean,eval/mean_reward"
    for i in $(seq 1 150); do echo "$((i * 1000)),0.5,$((i + off))"; echo "$((i * 1000 + 500)),0.5,"; done
  } > "$tmp/$run/progress.csv"
done
out=$("$vild" score "$tmp/a" "$tmp/b")
echo "$out"
# Mean of 100.5 and 200.5 is 150.5; standard error = sample std (70.71) / sqrt(2) = 50.0.
grep -q "over 2 runs): 150.5 ± 50.0" <<<"$out" || { echo "FAIL: expected score 150.5 ± 50.0"; exit 1; }
grep -Eq "$tmp/a +150500 +150 +100.5 +150.0 +150.0" <<<"$out" || { echo "FAIL: run a's row"; exit 1; }
json=$("$vild" score --last 10 --json "$tmp/a")
grep -q '"last_mean": 145.5' <<<"$json" || { echo "FAIL: --last 10 should average 141..150 = 145.5"; exit 1; }
# Bad input names the file.
if err=$("$vild" score "$tmp/missing" 2>&1); then echo "FAIL: a missing run must fail"; exit 1; fi
grep -q "$tmp/missing/progress.csv" <<<"$err" || { echo "FAIL: error should name the file: $err"; exit 1; }
echo "x,y" > "$tmp/a/progress.csv"
if err=$("$vild" score "$tmp/a" 2>&1); then echo "FAIL: a file without eval/mean_reward must fail"; exit 1; fi
grep -q "eval/mean_reward" <<<"$err" || { echo "FAIL: error should name the column: $err"; exit 1; }
echo "PASS"
