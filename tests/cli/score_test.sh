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
# --at: the mean of the evaluations within --window steps (run a at 50000 +- 2000: returns 48..52, mean 50).
at=$("$vild" score --at 50000 --window 2000 "$tmp/a")
grep -Eq "@50000" <<<"$at" || { echo "FAIL: --at column header: $at"; exit 1; }
grep -Eq "$tmp/a +150500 .* 50$" <<<"$at" || { echo "FAIL: --at 50000 should average 48..52 = 50: $at"; exit 1; }
# InfoGAIL's per-context columns: runs c1, c2 whose context 1 (c1) and context 0 (c2) score best over the last 100.
for run in c1 c2; do
  mkdir -p "$tmp/$run"
  { echo "time/total_timesteps,eval/mean_reward,eval/context_0,eval/context_1"
    for i in $(seq 1 150); do
      if [ "$run" = c1 ]; then echo "$((i * 1000)),$((i + 5)),$i,$((i + 10))"; else echo "$((i * 1000)),$((i + 15)),$((i + 30)),$i"; fi
    done
  } > "$tmp/$run/progress.csv"
done
ctx=$("$vild" score "$tmp/c1" "$tmp/c2")
echo "$ctx"
# Mean over contexts: 105.5 and 115.5 -> 110.5 ± 5.0; best context: 110.5 (c1, context 1) and 130.5 (c2, context 0).
grep -q "over 2 runs): 110.5 ± 5.0" <<<"$ctx" || { echo "FAIL: mean-over-contexts score"; exit 1; }
grep -q "best context (per run the context with the best last-100 mean; over 2 runs): 120.5 ± 10.0" <<<"$ctx" ||
  { echo "FAIL: best-context score"; exit 1; }
# A reference-code log (voot-t/vild_code results_IL format): 150 lines returning 1..150, c_k rising with k.
for i in $(seq 0 149); do
  printf 'Step %7d (g0.9+d1.1)s         | [D] min: 0.01       max: 4.27      | [R_te] min: 1.0 max: 2.0  Avg: %d.00 (1.50)  | w_noise: [0.03 0.05 0.%d1]\n' \
    $((i * 5000)) $((i + 1)) $((i % 9 + 1))
done > "$tmp/ref_s1.txt"
ref=$("$vild" score --at 100000 --window 0 "$tmp/ref_s1.txt")
echo "$ref"
# Last 100 of 1..150 = 51..150: 100.5; the line at step 100000 is i = 20, Avg 21; w_noise 0.03 < 0.05 < 0.x1: rho 1.
grep -Eq "ref_s1.txt +745000 +150 +100.5 +150.0 +150.0 +1.00 +- +21$" <<<"$ref" || { echo "FAIL: reference log row"; exit 1; }
printf 'Step 0 (g0.0+d0.0)s | [R_te] min: 1 max: 2\n' > "$tmp/bad.txt"
if err=$("$vild" score "$tmp/bad.txt" 2>&1); then echo "FAIL: a log line without Avg must fail"; exit 1; fi
grep -q "bad.txt: line 1" <<<"$err" || { echo "FAIL: error should name the file and line: $err"; exit 1; }
# Bad input names the file.
if err=$("$vild" score "$tmp/missing" 2>&1); then echo "FAIL: a missing run must fail"; exit 1; fi
grep -q "$tmp/missing/progress.csv" <<<"$err" || { echo "FAIL: error should name the file: $err"; exit 1; }
echo "x,y" > "$tmp/a/progress.csv"
if err=$("$vild" score "$tmp/a" 2>&1); then echo "FAIL: a file without eval/mean_reward must fail"; exit 1; fi
grep -q "eval/mean_reward" <<<"$err" || { echo "FAIL: error should name the column: $err"; exit 1; }
echo "PASS"
