#pragma once
// Process-wide settings measured to matter on 2 vCPUs (docs/benchmarks.md): glibc's default 128 KiB trim
// threshold returns every update's freed memory to the kernel and faults it back in (2-3x slower updates), and
// OpenBLAS's own worker threads spin on these small matrices (1.6x slower alone, far worse when the other core
// is busy) unless limited to one. The CLI and the test binaries call this once at start.

namespace vild {

void ConfigureRuntime();

}  // namespace vild
