#!/bin/bash
# libFuzzer runs of the input parsers (issue 32): the native loader, every importer and the YAML config loaders.
#   scripts/fuzz.sh [SECONDS_PER_TARGET=60] [TARGET...]      targets: native_loader importers config
#   scripts/fuzz.sh 0                                        only classify the saved findings
# Builds build-fuzz/ with clang (-fsanitize=fuzzer,address,undefined), then runs each target for the given time on a
# working corpus seeded from fuzz/corpus/<target>/. Crashing inputs land in build-fuzz/findings/ and are re-run
# one by one to name the first stack frame in vild's code (src/) or else the library they crash in. Exit status 1
# when a finding has a frame in vild's own code.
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
mkdir -p "$build"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DVILD_FUZZ=ON -DVILD_BUILD_TESTS=OFF -DVILD_BUILD_CLI=OFF -DVILD_TCMALLOC=OFF \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" > "$build/configure.log"
cmake --build "$build" -j"$(nproc)" --target "${targets[@]/#/fuzz_}" > "$build/build.log" || { tail -30 "$build/build.log"; exit 2; }
mkdir -p "$build/findings"
status=0
export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for t in "${targets[@]}"; do
  [ "$seconds" = 0 ] && break  # 0 seconds: only re-run and classify the findings already saved
  mkdir -p "$build/corpus/$t"
  log="$build/fuzz_$t.log"
  echo "fuzz_$t: ${seconds}s"
  # Fork mode with -ignore_*: a crash (say, inside libhdf5) is saved and the run goes on for its full time.
  # -rss_limit_mb / -malloc_limit_mb: a parser that believes a declared size and allocates it is a finding.
  "$build/fuzz/fuzz_$t" -fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1 -max_total_time="$seconds" \
    -timeout=20 -rss_limit_mb=2048 -malloc_limit_mb=1024 -artifact_prefix="$build/findings/$t-" \
    "$build/corpus/$t" "$root/fuzz/corpus/$t" > "$log" 2>&1 || true
  grep -E "^#[0-9]+: cov" "$log" | tail -1 | sed 's/^/  last: /'
  echo "  corpus: $(ls "$build/corpus/$t" | wc -l) inputs"
done
# Each finding re-run alone: its kind, the frame it faults in (the first one that is not the sanitizer's or
# libFuzzer's) and the first frame in vild's own code (src/) on its stack.
shopt -s nullglob
findings=("$build"/findings/*)
echo "findings: ${#findings[@]}"
for f in "${findings[@]}"; do
  t=$(basename "$f"); t=${t%%-*}
  out=$(timeout 120 "$build/fuzz/fuzz_$t" -runs=1 -timeout=20 -rss_limit_mb=2048 -malloc_limit_mb=1024 "$f" 2>&1 || true)
  kind=$(grep -m1 -oE "ERROR: (AddressSanitizer|UndefinedBehaviorSanitizer|LeakSanitizer|libFuzzer): [a-z-]+|runtime error: .*|detected memory leaks|out-of-memory|timeout" <<<"$out" || echo "no longer reproduces alone")
  frames=$(grep -E "^ +#[0-9]+ " <<<"$out" | grep -vE "__interceptor|__sanitizer|__asan|__lsan|__ubsan|fuzzer::|in (malloc|calloc|realloc|free|operator new)" || true)
  fault=$(head -1 <<<"$frames" | grep -oE " in [^ (]+|\(/[^ )+]+\.so[.0-9]*" | head -2 | tr -d '(' | tr '\n' ' ' || true)
  caller=$(grep -m1 -oE "/src/[^ ]+:[0-9]+" <<<"$frames" || true)
  echo "  $(basename "$f"): $kind, at${fault:- ?}${caller:+(vild frame: $caller)}"
  [[ "$fault" == *"/src/"* || "$fault" == *" vild::"* ]] && status=1
done
exit $status
