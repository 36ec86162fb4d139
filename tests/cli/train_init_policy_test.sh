#!/bin/bash
# `vild train --init-policy`: the RL policy starts from a policy file. Run by CTest with the vild binary and the
# project root (for the shipped Pendulum data and SAC expert).
set -euo pipefail
vild="$1"
root="$2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Step 0's evaluation is the policy before any update: the shipped SAC expert returns -212 ± 39 there, an untrained
# SAC policy about -1200 (the second run, without --init-policy, checks that the threshold separates them).
for run in warm cold; do
  init=(); [ "$run" = warm ] && init=(--init-policy "$root/experts/sac_Pendulum-v0_seed1.pt")
  "$vild" train --rl sac --env Pendulum-v0 --demos "$root/datasets/Pendulum-v0_gaussian.h5" --seed 1 \
    --steps 1000 --set eval_every=1000 --set update_threads=1 --set vild.update_threads=1 --quiet-ranking \
    "${init[@]}" --out "$tmp/$run" > "$tmp/$run.log"
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "eval/mean_reward") c = i }
           NR == 2 { print $c }' "$tmp/$run/progress.csv" > "$tmp/$run.eval0"
done
warm=$(cat "$tmp/warm.eval0"); cold=$(cat "$tmp/cold.eval0")
echo "step-0 evaluation: warm-started $warm, fresh $cold"
awk -v r="$warm" 'BEGIN { exit !(r > -400) }' || { echo "FAIL: warm-started step-0 return $warm <= -400"; exit 1; }
awk -v r="$cold" 'BEGIN { exit !(r < -400) }' || { echo "FAIL: fresh step-0 return $cold >= -400"; exit 1; }
grep -q "policy warm-started from $root/experts/sac_Pendulum-v0_seed1.pt" "$tmp/warm.log" ||
  { echo "FAIL: the run should say where its policy came from"; exit 1; }
grep -q "init_policy: \"$root/experts/sac_Pendulum-v0_seed1.pt\"" "$tmp/warm/config.yaml" ||
  { echo "FAIL: config.yaml should record init_policy"; exit 1; }
# A TRPO policy cannot start a SAC run; --init-policy with --resume is refused.
if err=$("$vild" train --rl sac --env Pendulum-v0 --demos "$root/datasets/Pendulum-v0_gaussian.h5" \
    --init-policy "$root/experts/trpo_Hopper-v2_seed1.pt" --out "$tmp/bad" 2>&1); then
  echo "FAIL: a TRPO Hopper policy must not start a SAC Pendulum run"; exit 1
fi
grep -q "trpo_Hopper-v2_seed1.pt" <<<"$err" || { echo "FAIL: the error should name the file: $err"; exit 1; }
if err=$("$vild" train --resume "$tmp/warm" --init-policy "$root/experts/sac_Pendulum-v0_seed1.pt" 2>&1); then
  echo "FAIL: --init-policy with --resume must fail"; exit 1
fi
grep -q "\-\-init-policy starts a new run" <<<"$err" || { echo "FAIL: unexpected error: $err"; exit 1; }
echo "ok"
