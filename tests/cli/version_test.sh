#!/bin/bash
# `vild --version` names the commit it was built from, LibTorch, the BLAS kernels and the malloc the binary runs on. Run by CTest with the vild
# binary and the malloc CMake linked it against ("tcmalloc" or "glibc").
set -euo pipefail
vild="$1"
expected_malloc="$2"
out=$("$vild" --version)
echo "$out"
grep -Eq "^vild 0.1.0 \(commit [0-9a-f]{10}(-dirty)?, LibTorch 1.13" <<<"$out" ||
  { echo "FAIL: expected 'vild 0.1.0 (commit <10 hex digits>[-dirty], LibTorch 1.13...'"; exit 1; }
grep -q "BLAS " <<<"$out" || { echo "FAIL: expected the BLAS label"; exit 1; }
grep -q "malloc $expected_malloc)" <<<"$out" || { echo "FAIL: expected 'malloc $expected_malloc'"; exit 1; }
