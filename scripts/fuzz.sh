#!/bin/bash
# libFuzzer runs of the input parsers (issue 32): the native loader, every importer and the YAML config loaders.
#   scripts/fuzz.sh [SECONDS_PER_TARGET=60] [TARGET...]      targets: native_loader importers config
# Builds build-fuzz/ with clang (-fsanitize=fuzzer,address,undefined), then runs each target for the given time on a
# working corpus seeded from fuzz/corpus/<target>/. Crashing inputs land in build-fuzz/findings/; the last line of
# each target's log (build-fuzz/fuzz_<target>.log) gives the executions and coverage. Exit status 1 on a finding.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(native_loader importers config)
if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  echo "installing clang and its libFuzzer runtime (Debian: clang, libclang-rt-14-dev)"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev >/dev/null
fi
build="$root/build-fuzz"
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DVILD_FUZZ=ON -DVILD_BUILD_TESTS=OFF -DVILD_BUILD_CLI=OFF -DVILD_TCMALLOC=OFF \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" > "$build.configure.log"
cmake --build "$build" -j"$(nproc)" --target "${targets[@]/#/fuzz_}" > "$build.build.log" || { tail -30 "$build.build.log"; exit 2; }
mkdir -p "$build/findings"
status=0
export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for t in "${targets[@]}"; do
  mkdir -p "$build/corpus/$t"
  log="$build/fuzz_$t.log"
  echo "fuzz_$t: ${seconds}s"
  # -rss_limit_mb: a parser that believes a declared size and allocates it is a finding, not an OOM of the machine.
  if ! "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
      -print_final_stats=1 -artifact_prefix="$build/findings/$t-" "$build/corpus/$t" "$root/fuzz/corpus/$t" > "$log" 2>&1; then
    status=1
    echo "  FINDING: $(grep -m1 -E 'ERROR|SUMMARY|deadly signal|timeout|out-of-memory' "$log")"
  fi
  grep -E "^stat::number_of_executed_units|^stat::average_exec_per_sec|^stat::peak_rss_mb" "$log" | sed 's/^/  /'
  grep -E "^#[0-9]+ +DONE" "$log" | tail -1 | sed 's/^/  /'
done
ls "$build/findings" | sed 's/^/  finding: /'
exit $status
