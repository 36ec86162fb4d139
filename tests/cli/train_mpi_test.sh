#!/bin/bash
# `mpirun -np 2 vild rl|train` (issue 34): one data-parallel run. A 2-rank TRPO run stopped at 6,000 steps and
# resumed to 12,000 writes the rows (and episodes) of a straight 12,000-step 2-rank run, bit for bit; the batch is
# both ranks' (1,200 steps per iteration on Pendulum: 600 each); a resume on 1 rank, or SAC on 2, is refused with
# an error naming the cause; `vild train` (VILD-TRPO) on 2 ranks writes one run directory with its ranking.
# Run by CTest with the vild binary (built with VILD_MPI) and the shipped datasets folder.
set -euo pipefail
vild="$1"
datasets="$2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
export OMPI_MCA_btl_vader_single_copy_mechanism=none
export OMPI_MCA_rmaps_base_oversubscribe=1
mpi=(mpirun -np 2 --allow-run-as-root --oversubscribe --bind-to none)
common=(--env Pendulum-v0 --seed 3 --threads 1 --set eval_every=2400 --set eval_episodes=2 --set checkpoint_every=4800)

# 1. Straight 12,000 steps, and 6,000 + resume to 12,000, both on 2 ranks.
"${mpi[@]}" "$vild" rl --algo trpo "${common[@]}" --steps 12000 --out "$tmp/straight" > "$tmp/straight.log" 2>&1 ||
  { cat "$tmp/straight.log"; fail "the 2-rank run failed"; }
grep -q "data-parallel on 2 ranks" "$tmp/straight.log" || fail "the first line should name the 2 ranks"
[ "$(grep -c "vild rl:" "$tmp/straight.log")" = 1 ] || fail "only rank 0 should print"
"${mpi[@]}" "$vild" rl --algo trpo "${common[@]}" --steps 6000 --out "$tmp/resumed" > /dev/null 2>&1 || fail "first half failed"
"${mpi[@]}" "$vild" rl --resume "$tmp/resumed" --steps 12000 --threads 1 > "$tmp/resume.log" 2>&1 ||
  { cat "$tmp/resume.log"; fail "the 2-rank resume failed"; }
# Columns 4-5 (fps, elapsed seconds) are wall-clock; everything else must match.
cut -d, -f1-3,6- "$tmp/straight/progress.csv" > "$tmp/a.csv"
cut -d, -f1-3,6- "$tmp/resumed/progress.csv" > "$tmp/b.csv"
diff "$tmp/a.csv" "$tmp/b.csv" > /dev/null || { diff "$tmp/a.csv" "$tmp/b.csv" | head; fail "resumed rows differ"; }
diff <(cut -d, -f1-3 "$tmp/straight/monitor.csv") <(cut -d, -f1-3 "$tmp/resumed/monitor.csv") > /dev/null ||
  fail "resumed episodes differ"
[ "$(wc -l < "$tmp/a.csv")" -ge 6 ] || fail "expected at least 5 evaluation rows"
# Both ranks' episodes are counted: iteration 1 ends at 1,200 steps (600 per rank, 3 Pendulum episodes each).
awk -F, 'NR == 3 && $1 != 1200 { exit 1 }' "$tmp/straight/monitor.csv" || fail "the first batch should be 1,200 steps"
[ "$(awk -F, 'NR > 2 && $1 == 1200' "$tmp/straight/monitor.csv" | wc -l)" = 6 ] || fail "6 episodes in the first batch"

# 2. The checkpoint holds 2 ranks' agents: resuming on 1 rank is refused, naming both counts.
if err=$("$vild" rl --resume "$tmp/straight" --steps 14000 2>&1); then fail "a 1-rank resume should fail"; fi
grep -q "written by a run on 2 rank(s); resume it on as many (mpirun -np 2), not 1" <<<"$err" || { echo "$err"; fail "rank-count error"; }

# 3. SAC has no data-parallel update: a clear error, no run directory left behind.
if err=$("${mpi[@]}" "$vild" rl --algo sac --env Pendulum-v0 --steps 1000 --out "$tmp/sac" 2>&1); then fail "sac on 2 ranks should fail"; fi
grep -q "sac has no data-parallel update" <<<"$err" || { echo "$err"; fail "sac error"; }
[ ! -e "$tmp/sac" ] || fail "a run that cannot start leaves no directory"

# 4. VILD-TRPO on 2 ranks: one run directory, the demonstrators ranked, report.json from rank 0.
"${mpi[@]}" "$vild" train --algo vild --env Pendulum-v0 --demos "$datasets/Pendulum-v0_gaussian.h5" --steps 4000 \
  --seed 1 --threads 1 --quiet-ranking --set eval_every=2000 --set eval_episodes=1 --out "$tmp/vild" \
  > "$tmp/vild.log" 2>&1 || { cat "$tmp/vild.log"; fail "VILD on 2 ranks failed"; }
for f in config.yaml progress.csv monitor.csv demonstrator_quality.csv demonstrator_quality.json report.json \
         checkpoint.pt policy.pt best_model.pt; do
  [ -s "$tmp/vild/$f" ] || fail "VILD run lacks $f"
done
grep -q "Estimated demonstrator quality" "$tmp/vild.log" || fail "rank 0 should print the ranking"
echo "ok: 2-rank resume bit-identical, rank-count and SAC errors, VILD on 2 ranks"
