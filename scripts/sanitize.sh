#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (issue 32), in build-asan/:
#   scripts/sanitize.sh [CTEST_ARGS...]      e.g. scripts/sanitize.sh -L env   or   -R Reliability
# vild's own code is instrumented; LibTorch, MuJoCo and HDF5 are Debian's (uninstrumented) libraries. tcmalloc is
# off (it cannot stand beside ASan's allocator); warnings are not errors here (GCC 12's -Wmaybe-uninitialized fires
# inside libstdc++ under the instrumentation). Any report fails its test (halt_on_error). About 3x the normal time.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
build=build-asan
flags="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVILD_TCMALLOC=OFF -DVILD_WARNINGS_AS_ERRORS=OFF \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" > /dev/null
cmake --build "$build" -j"$(nproc)"
# Leak reports from LibTorch's and OpenBLAS's process-lifetime allocations are not vild's: suppressed by library.
supp="$PWD/$build/lsan.supp"
printf 'leak:libtorch\nleak:libc10\nleak:libopenblas\nleak:libgomp\nleak:libhdf5\nleak:libmujoco\n' > "$supp"
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:detect_odr_violation=0:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$supp"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 3600 "$@"
