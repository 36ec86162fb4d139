#!/bin/bash
# `mpirun -np 2 vild sweep` (issue 34): four tiny Pendulum jobs on 2 ranks finish, each exactly once, with both
# ranks busy at the start; a re-run runs nothing; an mpirun killed during a job, restarted with the same command,
# resumes that job without repeating its rows and leaves finished jobs alone. Run by CTest with the vild binary
# (built with VILD_MPI).
set -euo pipefail
vild="$1"
tmp=$(mktemp -d)
trap 'pkill -9 -f "$tmp" 2>/dev/null || true; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
export OMPI_MCA_btl_vader_single_copy_mechanism=none   # containers without CMA
export OMPI_MCA_rmaps_base_oversubscribe=1            # 2 ranks may exceed the cores the container shows
mpi=(mpirun -np 2 --allow-run-as-root --oversubscribe --bind-to none)
cat > "$tmp/grid.yaml" <<YAML
out: $tmp/out
data: $(cd "$(dirname "$0")/../.." && pwd)/datasets
seeds: 1-2
steps: 3000
tasks:
  - {env: Pendulum-v0}
methods:
  - {name: gail, set: [eval_every=1000, eval_episodes=1]}
  - {name: bc, set: [eval_every=1000, eval_episodes=1]}
YAML
# 1. Four jobs on two ranks: all done, each started once, two running at once.
out=$("${mpi[@]}" "$vild" sweep "$tmp/grid.yaml" 2>&1) || { echo "$out"; fail "the MPI sweep failed"; }
echo "$out" | tail -6
grep -q "4 jobs, 2 at a time" <<<"$out" || fail "two ranks should give two job slots"
grep -q "4 of 4 jobs done, 0 failed (4 run by this call)" <<<"$out" || fail "all four jobs should run once"
first_done=$(grep -n " done " <<<"$out" | head -1 | cut -d: -f1)
running_before=$(head -n "$first_done" <<<"$out" | grep -c " running ")
[ "$running_before" -ge 2 ] || fail "both ranks should have had a job before the first finished ($running_before)"
for j in gail/s1 gail/s2 bc/s1 bc/s2; do
  p="$tmp/out/Pendulum-v0/gaussian/$j/progress.csv"
  [ -f "$tmp/out/Pendulum-v0/gaussian/$j/report.json" ] || fail "$j has no report.json"
  [ "$(cut -d, -f1 "$p" | grep -cx 0)" = 1 ] || fail "$j's progress.csv should start once"
done
# 2. A re-run under MPI runs nothing and rewrites nothing.
before=$(stat -c %Y "$tmp/out/Pendulum-v0/gaussian/bc/s2/progress.csv")
again=$("${mpi[@]}" "$vild" sweep "$tmp/grid.yaml" 2>&1)
grep -q "4 of 4 jobs done, 0 failed (0 run by this call)" <<<"$again" || fail "a finished sweep should run nothing: $again"
[ "$(stat -c %Y "$tmp/out/Pendulum-v0/gaussian/bc/s2/progress.csv")" = "$before" ] || fail "a finished run was rewritten"
# 3. The same sweep with a third, longer seed, killed during it and restarted: the two finished seeds are left
#    alone, the interrupted one resumes from its checkpoint.
sed -e "s|seeds: 1-2|seeds: 1-3|" -e "s|steps: 3000|steps: 40000|" -e "/name: bc/d" \
    -e "s|eval_episodes=1]|eval_episodes=1, checkpoint_every=5000]|" "$tmp/grid.yaml" > "$tmp/kill.yaml"
"${mpi[@]}" "$vild" sweep "$tmp/kill.yaml" > "$tmp/kill1.out" 2>&1 &
sweep=$!
run="$tmp/out/Pendulum-v0/gaussian/gail/s3"
done1="$tmp/out/Pendulum-v0/gaussian/gail/s1"
done1_mtime=$(stat -c %Y "$done1/progress.csv")
for _ in $(seq 900); do [ -f "$run/checkpoint.pt" ] && break; sleep 0.1; done
[ -f "$run/checkpoint.pt" ] || fail "no checkpoint within 90 s"
kill -TERM "$sweep"
wait "$sweep" 2>/dev/null || true
for _ in $(seq 100); do pgrep -f "train .*$run" > /dev/null || break; sleep 0.1; done
if pgrep -f "train .*$run" > /dev/null; then fail "the job outlived its killed mpirun"; fi
sleep 1
resumed=$("${mpi[@]}" "$vild" sweep "$tmp/kill.yaml" 2>&1)
grep -q "3 of 3 jobs done, 0 failed (1 run by this call)" <<<"$resumed" || fail "only the interrupted job should run: $resumed"
[ "$(stat -c %Y "$done1/progress.csv")" = "$done1_mtime" ] || fail "a finished job was rerun"
dups=$(cut -d, -f1 "$run/progress.csv" | sort | uniq -d)
[ -z "$dups" ] || fail "progress.csv repeats steps after the resume: $dups"
[ "$(tail -1 "$run/progress.csv" | cut -d, -f1)" = 40000 ] || fail "the resumed run should end at 40000 steps"
echo "ok"
