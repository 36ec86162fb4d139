#!/bin/bash
# `vild sweep`: a grid of tiny Pendulum jobs. All finish once; a re-run runs nothing; a sweep killed with -9 takes
# its jobs with it and, restarted, resumes the interrupted one without repeating rows or finished jobs; a job that
# cannot start fails with its error while the others finish; a missing dataset is generated. Run by CTest with the
# vild binary.
set -euo pipefail
vild="$1"
tmp=$(mktemp -d)
trap 'pkill -9 -f "$tmp" 2>/dev/null || true; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cat > "$tmp/grid.yaml" <<YAML
out: $tmp/out
data: data
seeds: 1-2
steps: 3000
tasks:
  - {env: Pendulum-v0}
methods:
  - {name: gail, set: [eval_every=1000, eval_episodes=1]}
  - {name: bc, set: [eval_every=1000, eval_episodes=1]}
YAML
# 1. Four jobs, two at a time, after generating the missing dataset.
out=$("$vild" sweep "$tmp/grid.yaml" --jobs 2)
echo "$out" | tail -3
[ -f "$tmp/data/Pendulum-v0_gaussian.h5" ] || fail "the missing dataset should have been generated"
grep -q "4 of 4 jobs done, 0 failed (4 run by this call)" <<<"$out" || fail "all four jobs should finish"
for j in gail/s1 gail/s2 bc/s1 bc/s2; do
  [ -f "$tmp/out/Pendulum-v0/gaussian/$j/report.json" ] || fail "$j has no report.json"
done
grep -q '"steps": 3000' "$tmp/out/sweep.json" || fail "sweep.json should record the scaled budget"
# 2. Restarted, it runs nothing and rewrites no run.
before=$(stat -c %Y "$tmp/out/Pendulum-v0/gaussian/gail/s1/progress.csv")
sleep 1
again=$("$vild" sweep "$tmp/grid.yaml" --jobs 2)
grep -q "4 of 4 jobs done, 0 failed (0 run by this call)" <<<"$again" || fail "a finished sweep should run nothing: $again"
[ "$(stat -c %Y "$tmp/out/Pendulum-v0/gaussian/gail/s1/progress.csv")" = "$before" ] || fail "a finished run was rewritten"
# A slice of the grid run later (one more seed) adds its job to sweep.json and keeps the others listed.
"$vild" sweep "$tmp/grid.yaml" --method gail --seeds 3 > /dev/null
[ "$(grep -c '"id"' "$tmp/out/sweep.json")" = 5 ] || fail "sweep.json should list the earlier jobs and the slice's"
"$vild" table "$tmp/out" --no-paper | grep -q "GAIL | .*\[3\]" || fail "vild table should see all three GAIL seeds"
rm -rf "$tmp/out/Pendulum-v0/gaussian/gail/s3" "$tmp/out/Pendulum-v0/gaussian/gail/s3.log"
python3 - "$tmp/out/sweep.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["jobs"] = [x for x in j["jobs"] if not x["id"].endswith("gail/s3")]
json.dump(j, open(sys.argv[1], "w"))
PY
status=$("$vild" sweep "$tmp/grid.yaml" --status)
grep -q "4 jobs: 4 done, 0 running, 0 interrupted, 0 pending, 0 failed" <<<"$status" || fail "--status: $status"
# 3. kill -9 during a job: the job dies with the sweep; the restarted sweep resumes it and finishes the rest.
sed -e "s|$tmp/out|$tmp/kill|" -e "s|steps: 3000|steps: 40000|" -e "/name: bc/d" \
    -e "s|eval_episodes=1]|eval_episodes=1, checkpoint_every=5000]|" "$tmp/grid.yaml" > "$tmp/kill.yaml"
"$vild" sweep "$tmp/kill.yaml" > "$tmp/kill1.out" 2>&1 &
sweep=$!
run="$tmp/kill/Pendulum-v0/gaussian/gail/s1"
for _ in $(seq 600); do [ -f "$run/checkpoint.pt" ] && break; sleep 0.1; done
[ -f "$run/checkpoint.pt" ] || fail "no checkpoint within 60 s"
kill -9 "$sweep"
wait "$sweep" 2>/dev/null || true
for _ in $(seq 50); do pgrep -f "train .*$run" > /dev/null || break; sleep 0.1; done
if pgrep -f "train .*$run" > /dev/null; then fail "the job outlived its killed sweep"; fi
"$vild" sweep "$tmp/kill.yaml" --status | grep -Eq "(interrupted|done) +Pendulum-v0/gaussian/gail/s1" ||
  fail "the killed job should be interrupted (or done, had it finished first)"
resumed=$("$vild" sweep "$tmp/kill.yaml")
grep -q "2 of 2 jobs done, 0 failed" <<<"$resumed" || fail "the restarted sweep should finish both: $resumed"
dups=$(cut -d, -f1 "$run/progress.csv" | sort | uniq -d)
[ -z "$dups" ] || fail "progress.csv repeats steps after the resume: $dups"
[ "$(tail -1 "$run/progress.csv" | cut -d, -f1)" = 40000 ] || fail "the resumed run should end at 40000 steps"
# 4. A job that cannot start fails with its error; the other jobs still finish; the exit status is 1.
sed -e "s|$tmp/out|$tmp/bad|" -e "s|name: bc, set: \[|name: bc, set: [no_such_key=1, |" -e "s|seeds: 1-2|seeds: 1|" \
    "$tmp/grid.yaml" > "$tmp/bad.yaml"
if bad=$("$vild" sweep "$tmp/bad.yaml" 2>&1); then fail "a sweep with a failed job should exit 1"; fi
grep -Eq "failed +Pendulum-v0/gaussian/bc/s1 .*no_such_key" <<<"$bad" || fail "the failed job should show its error: $bad"
grep -q "1 of 2 jobs done, 1 failed" <<<"$bad" || fail "the gail job should still finish: $bad"
# 5. Bad grids are errors naming the file and key.
printf 'tasks: [{env: Pendulum-v0, noise: [gauss]}]\nmethods: [vild]\nseeds: [1]\n' > "$tmp/typo.yaml"
if err=$("$vild" sweep "$tmp/typo.yaml" 2>&1); then fail "a bad noise type should be an error"; fi
grep -q "vild: error: $tmp/typo.yaml: tasks: Pendulum-v0: unknown noise type 'gauss'" <<<"$err" || fail "message: $err"
echo "ok"
