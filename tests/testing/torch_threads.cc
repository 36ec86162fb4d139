// Learning tests run LibTorch on one intra-op thread: deterministic reductions, and no spinning pools on 2 vCPUs.
#include <torch/torch.h>

namespace {
const bool kOneThread = [] {
  torch::set_num_threads(1);
  return true;
}();
}  // namespace
