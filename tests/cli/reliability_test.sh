#!/bin/bash
# Bad input, full disks, kills and concurrent use (issue 32): each case is one CTest test, run with the vild binary,
# the project root and the case's name.
set -uo pipefail
vild="$1"
root="$2"
case="$3"
tmp=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$tmp"' EXIT
demos="$root/datasets/Pendulum-v0_gaussian.h5"
fail() { echo "FAIL: $*"; exit 1; }
# expect_error STATUS PATTERN CMD...: the command exits with STATUS and its stderr starts "vild: error:" and matches.
expect_error() {
  local want="$1" pattern="$2"; shift 2
  local err status
  err=$("$@" 2>&1 >/dev/null); status=$?
  echo "$* -> $status: $err" | head -3
  [ "$status" = "$want" ] || fail "exit status $status, expected $want: $*"
  grep -q "^vild: error: " <<<"$err" || fail "no 'vild: error:' prefix: $err"
  grep -Eq -- "$pattern" <<<"$err" || fail "message does not match '$pattern': $err"
}
# A short Pendulum TRPO run: 2000 steps, an evaluation every 500 and a checkpoint every 1000.
short_run() { "$vild" rl --env Pendulum-v0 --seed 1 --steps 2000 --set eval_every=500 --set checkpoint_every=1000 \
  --set eval_episodes=1 --set min_batch_steps=500 --out "$1" "${@:2}" > "$1.log"; }

case "$case" in
OutOfRangeFlagsAreUsageErrorsWithStatus2)
  expect_error 2 "--steps: '-5' is not a positive integer" "$vild" rl --env Pendulum-v0 --steps -5 --out "$tmp/r"
  expect_error 2 "--steps: '0' is not a positive integer" "$vild" train --env Pendulum-v0 --demos "$demos" --steps 0 --out "$tmp/r"
  expect_error 2 "--seed: '-1' is not a seed" "$vild" rl --env Pendulum-v0 --seed -1 --out "$tmp/r"
  expect_error 2 "--threads: Value 0 not in range 1 to 1024" "$vild" train --env Pendulum-v0 --demos "$demos" --threads 0 --out "$tmp/r"
  expect_error 2 "--pairs: '0' is not a positive integer" "$vild" data generate --env Pendulum-v0 --pairs 0 --out "$tmp/d.h5"
  expect_error 2 "--pairs: '-5' is not a positive integer" "$vild" data generate --env Pendulum-v0 --pairs -5 --out "$tmp/d.h5"
  expect_error 2 "--episodes: 'x' is not a positive integer" "$vild" demo --episodes x
  [ ! -e "$tmp/r" ] && [ ! -e "$tmp/d.h5" ] || fail "a refused command left output behind"
  # --steps 1e3 is 1000 steps, as in the config files.
  "$vild" rl --env Pendulum-v0 --steps 1e3 --set eval_every=1000 --set eval_episodes=1 --out "$tmp/ok" > /dev/null ||
    fail "--steps 1e3 should run"
  grep -q "^steps: 1000$" "$tmp/ok/config.yaml" || fail "--steps 1e3 should be 1000 steps"
  ;;
SetValuesAreRangeCheckedInTheirOwnType)
  expect_error 1 "eval_episodes: 4294967297 is out of range \(at most 2147483647\)" \
    "$vild" rl --env Pendulum-v0 --set eval_episodes=4294967297 --out "$tmp/r"
  expect_error 1 "update_threads: 4294967298 is out of range \(at most 2147483647\)" \
    "$vild" train --env Pendulum-v0 --demos "$demos" --set disc.update_threads=4294967298 --out "$tmp/r"
  expect_error 1 "steps: 1e30 is out of range" "$vild" rl --env Pendulum-v0 --set steps=1e30 --out "$tmp/r"
  ;;
MessagesNameTheFileAndHaveThePrefix)
  expect_error 1 "config file $tmp is a directory" "$vild" rl --env Pendulum-v0 --config "$tmp" --out "$tmp/r"
  printf '\x7fELF\x00\x01\x02' > "$tmp/binary.yaml"
  expect_error 1 "config file $tmp/binary.yaml is not a YAML text file" "$vild" rl --env Pendulum-v0 --config "$tmp/binary.yaml" --out "$tmp/r"
  printf 'default: [1, 2\n' > "$tmp/bad.yaml"
  expect_error 1 "config file $tmp/bad.yaml: yaml-cpp: error at line 2" "$vild" rl --env Pendulum-v0 --config "$tmp/bad.yaml" --out "$tmp/r"
  : > "$tmp/empty.yaml"
  expect_error 1 "config file $tmp/empty.yaml is empty" "$vild" rl --env Pendulum-v0 --config "$tmp/empty.yaml" --out "$tmp/r"
  printf '# only a comment\n' > "$tmp/comment.yaml"
  expect_error 1 "config file $tmp/comment.yaml is empty" "$vild" rl --env Pendulum-v0 --config "$tmp/comment.yaml" --out "$tmp/r"
  expect_error 1 "--init-policy $tmp/none.pt does not exist" "$vild" rl --env Pendulum-v0 --init-policy "$tmp/none.pt" --out "$tmp/r"
  [ ! -e "$tmp/r" ] || fail "a run that could not start left its directory behind"
  short_run "$tmp/run" || fail "the short run failed"
  head -c 100 /dev/urandom > "$tmp/run/checkpoint.pt"
  expect_error 1 "checkpoint $tmp/run/checkpoint.pt is damaged or is not a vild checkpoint" \
    "$vild" rl --resume "$tmp/run" --steps 3000
  expect_error 2 "The following argument was not expected: --bogus|--bogus" "$vild" rl --bogus
  ;;
ResumeTakesOnlyStepsAndNeverShortensARun)
  short_run "$tmp/run" || fail "the short run failed"
  cp "$tmp/run/config.yaml" "$tmp/config.before"
  expect_error 1 "--algo cannot change it" "$vild" rl --resume "$tmp/run" --algo sac
  expect_error 1 "--env cannot change it" "$vild" rl --resume "$tmp/run" --env Hopper-v2
  expect_error 1 "--set cannot change it" "$vild" rl --resume "$tmp/run" --set max_kl=0.5
  expect_error 1 "--steps 1000 is below the 2000 steps of $tmp/run/config.yaml" "$vild" rl --resume "$tmp/run" --steps 1000
  cmp -s "$tmp/config.before" "$tmp/run/config.yaml" || fail "a refused resume rewrote config.yaml"
  "$vild" rl --resume "$tmp/run" --steps 3000 > /dev/null || fail "--resume --steps 3000 should extend the run"
  grep -q "^steps: 3000$" "$tmp/run/config.yaml" || fail "the extended run's config.yaml should say 3000 steps"
  ;;
ResumeNeverLosesRowsOnDisk)
  short_run "$tmp/run" || fail "the short run failed"
  rows=$(wc -l < "$tmp/run/progress.csv")
  # A rewrite that cannot happen (its temporary is a directory) fails cleanly with every row still on disk.
  printf '999999,1,2' >> "$tmp/run/progress.csv"   # and a line cut short by a kill during its append
  mkdir "$tmp/run/progress.csv.tmp"
  cp "$tmp/run/progress.csv" "$tmp/progress.before"
  expect_error 1 "cannot write $tmp/run/progress.csv" "$vild" rl --resume "$tmp/run" --steps 3000
  cmp -s "$tmp/progress.before" "$tmp/run/progress.csv" || fail "a failed resume changed progress.csv"
  rmdir "$tmp/run/progress.csv.tmp"
  "$vild" rl --resume "$tmp/run" --steps 3000 > /dev/null || fail "the resume should go on"
  grep -q "^999999," "$tmp/run/progress.csv" && fail "the cut-short line should be dropped"
  head -1 "$tmp/run/progress.csv" | grep -q "^time/total_timesteps," || fail "progress.csv lost its header"
  after=$(wc -l < "$tmp/run/progress.csv")
  # Batches of 600 steps (whole 200-step episodes, >= 500): the 2000-step run logs its header and the evaluations at
  # 0, 600, ..., 2400 (6 lines); to 3000 adds the one at 3000. None lost, none repeated.
  [ "$rows" = 6 ] && [ "$after" = 7 ] || fail "rows before $rows (expected 6), after the resume $after (expected 7)"
  [ "$(cut -d, -f1 "$tmp/run/progress.csv" | sort | uniq -d)" = "" ] || fail "repeated rows"
  "$vild" score "$tmp/run" > /dev/null || fail "vild score should read the resumed run"
  ;;
AFullDiskIsACleanErrorAndKeepsThePreviousFiles)
  [ -w /dev/full ] || { echo "no /dev/full: skipped"; exit 0; }
  short_run "$tmp/run" || fail "the short run failed"
  sum=$(md5sum < "$tmp/run/checkpoint.pt")
  ln -s /dev/full "$tmp/run/checkpoint.pt.tmp"   # the next checkpoint write meets ENOSPC
  expect_error 1 "cannot write $tmp/run/checkpoint.pt: .*(No space left on device|failed writing)" \
    "$vild" rl --resume "$tmp/run" --steps 4000
  [ ! -e "$tmp/run/checkpoint.pt.tmp" ] && [ ! -L "$tmp/run/checkpoint.pt.tmp" ] || fail "checkpoint.pt.tmp left behind"
  [ "$(md5sum < "$tmp/run/checkpoint.pt")" = "$sum" ] || fail "the previous checkpoint changed"
  mkdir "$tmp/run3"; ln -s /dev/full "$tmp/run3/best_model.pt.tmp"  # a small write: a new run's best policy
  expect_error 1 "cannot write $tmp/run3/best_model.pt: No space left on device" \
    "$vild" rl --env Pendulum-v0 --steps 1000 --set eval_every=500 --set eval_episodes=1 --out "$tmp/run3"
  [ ! -L "$tmp/run3/best_model.pt.tmp" ] || fail "best_model.pt.tmp left behind"
  ;;
OneProcessPerRunDirectory)
  "$vild" rl --env Pendulum-v0 --steps 2000000 --set eval_episodes=1 --set checkpoint_every=5000 --out "$tmp/run" \
    > "$tmp/first.log" 2>&1 &
  first=$!
  for _ in $(seq 1 300); do [ -s "$tmp/run/checkpoint.pt" ] && break; sleep 0.1; done
  [ -s "$tmp/run/checkpoint.pt" ] || fail "the first run did not write its checkpoint"
  expect_error 1 "run directory $tmp/run is in use by another vild process \(pid $first\)" \
    "$vild" rl --env Pendulum-v0 --steps 1000 --out "$tmp/run"
  expect_error 1 "run directory $tmp/run is in use by another vild process" "$vild" rl --resume "$tmp/run"
  kill -9 "$first"; wait "$first" 2>/dev/null
  # The lock dies with its process: after the kill -9 the run resumes.
  "$vild" rl --resume "$tmp/run" --steps 2000000 > "$tmp/second.log" 2>&1 &
  second=$!
  for _ in $(seq 1 600); do grep -qE "resumed|error" "$tmp/second.log" && break; sleep 0.1; done  # slow under ASan
  kill "$second" 2>/dev/null; wait "$second" 2>/dev/null
  grep -q "in use" "$tmp/second.log" && fail "a killed run's directory stayed locked"
  grep -q "(resumed)" "$tmp/second.log" || fail "the run should resume after the kill: $(cat "$tmp/second.log")"
  ;;
*) fail "unknown case $case" ;;
esac
echo "PASS $case"
