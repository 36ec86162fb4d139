#pragma once
// Adam with the update of one parameter as a single pass over its elements (first and second moments, bias
// corrections and the step together), instead of LibTorch's seven tensor ops per parameter. The same algorithm
// and state as torch::optim::Adam (so checkpoints written by either load into the other); the numbers agree to
// float rounding. The SAC and VILD-SAC steps run six Adams per env step on about 30 small tensors, where the per-op
// overhead, not the arithmetic, was the cost.

#include <vector>

#include <torch/torch.h>

namespace vild::nn {

class FusedAdam : public torch::optim::Adam {
 public:
  // `parallel`: the per-parameter passes run on the two update threads (nn/sharded.h), with the same numbers.
  FusedAdam(std::vector<torch::Tensor> params, torch::optim::AdamOptions options, bool parallel = false);

  // torch::optim::Adam::step for every parameter it cannot fuse (not a contiguous float CPU tensor, a sparse
  // gradient, weight decay or AMSGrad); the fused pass for the others.
  torch::Tensor step(LossClosure closure = nullptr) override;

 private:
  bool parallel_ = false;
};

}  // namespace vild::nn
