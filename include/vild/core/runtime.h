#pragma once
// Process-wide settings measured to matter on 2 vCPUs (docs/benchmarks.md): glibc's default 128 KiB trim
// threshold returns every update's freed memory to the kernel and faults it back in (2-3x slower updates), and
// OpenBLAS's own worker threads spin on these small matrices (1.6x slower alone, far worse when the other core
// is busy) unless limited to one. The CLI and the test binaries call this once at start.

#include <string>

namespace vild {

void ConfigureRuntime();

// The kernel family OpenBLAS runs ("Haswell", "SkylakeX", "Cooperlake", ...), or "" when the BLAS behind LibTorch
// is not OpenBLAS. OpenBLAS picks it for the CPU when it loads, unless OPENBLAS_CORETYPE names one: on these
// AVX-512 machines its AVX-512 kernels run the updates' GEMMs 1.75x faster than the AVX2 (Haswell) ones.
std::string BlasCore();

// The malloc in use: "tcmalloc" when the CLI was linked against it (VILD_TCMALLOC; 4-11 % faster updates from
// LibTorch's many small allocations, docs/benchmarks.md), else "glibc".
std::string Allocator();

}  // namespace vild
