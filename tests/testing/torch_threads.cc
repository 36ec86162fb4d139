// Learning tests run LibTorch on one intra-op thread (deterministic reductions) with the CLI's runtime settings:
// one OpenBLAS thread (its spinning pool stalls the tests when the other vCPU is busy) and no malloc trimming.
#include <torch/torch.h>

#include "vild/core/runtime.h"

namespace {
const bool kOneThread = [] {
  vild::ConfigureRuntime();
  torch::set_num_threads(1);
  return true;
}();
}  // namespace
