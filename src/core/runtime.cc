#include "vild/core/runtime.h"

#include <dlfcn.h>
#include <malloc.h>

namespace vild {

void ConfigureRuntime() {
  // glibc only (tcmalloc ignores mallopt).
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  // Looked up at run time: the BLAS behind LibTorch is whatever libblas.so.3 points at (OpenBLAS after setup.sh).
  using SetThreads = void (*)(int);
  if (auto* set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) set(1);
}

std::string BlasCore() {
  using CoreName = char* (*)();
  auto* name = reinterpret_cast<CoreName>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  const char* core = name != nullptr ? name() : nullptr;
  return core != nullptr ? core : "";
}

std::string Allocator() { return dlsym(RTLD_DEFAULT, "tc_malloc") != nullptr ? "tcmalloc" : "glibc"; }

}  // namespace vild
