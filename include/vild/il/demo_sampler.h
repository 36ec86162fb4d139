#pragma once
// Demonstration batches for every imitation method: uniform batches (the first B rows of a fresh permutation),
// the reference's importance sampling toward low-noise demonstrators (vild_method.md §1.8), and the rows gathered
// with their demonstrator k.

#include <cstdint>
#include <vector>

#include <torch/torch.h>

#include "vild/core/rng.h"
#include "vild/data/dataset.h"
#include "vild/nn/sharded.h"

namespace vild::il {

// Demonstrations as tensors, rows grouped by demonstrator (Dataset's order).
struct DemoTensors {
  torch::Tensor obs;      // (N, obs_dim) f32
  torch::Tensor actions;  // (N, act_dim) f32, the noisy u
  torch::Tensor k;        // (N) int64
  std::vector<data::IndexRange> ranges;  // (K) rows of each demonstrator
  int64_t size() const { return obs.size(0); }
  int64_t num_demonstrators() const { return static_cast<int64_t>(ranges.size()); }
};
DemoTensors ToTensors(const data::Dataset& dataset);

// Demonstration rows gathered for one step.
struct DemoRows {
  torch::Tensor obs;  // (B, ds)
  torch::Tensor u;    // (B, da) the noisy demonstrated actions
  torch::Tensor k;    // (B) int64 demonstrator ids
};

// One importance-sampled batch.
struct IsBatch {
  torch::Tensor index;    // (B) int64 demo rows
  torch::Tensor weight;   // (B) f32: w(k) for the demo term
  std::vector<double> proposal;  // (K) p~(k)
};

// The weights of an importance-sampled row from k: min(1, 1/(K p~(k))), 1/(K p~(k)), or 1.
enum class IsWeights { kTruncated, kUntruncated, kUnit };

class DemoSampler {
 public:
  // `gen` (shared, not copied) draws the uniform batches; `is_seed` seeds the importance sampler's own stream.
  DemoSampler(DemoTensors demos, int64_t batch_size, nn::Sharding sharding, at::Generator gen, uint64_t is_seed);

  torch::Tensor UniformIndex();                      // (B) first B of a fresh permutation
  DemoRows Gather(const torch::Tensor& index) const;  // the rows at index (B), halves on the update threads
  // B rows: k ~ proposal, then a row of k's block. reference_draw: the reference's index arithmetic (in effect
  // with replacement from a window that shrinks at its top end, §4.7); else without replacement within k.
  IsBatch ImportanceSample(const std::vector<double>& proposal, IsWeights weights, bool reference_draw);

  const DemoTensors& demos() const { return demos_; }
  int64_t batch_size() const { return batch_size_; }
  Rng& is_rng() { return rng_; }
  const Rng& is_rng() const { return rng_; }

 private:
  DemoTensors demos_;
  int64_t batch_size_;
  nn::Sharding sharding_;
  at::Generator gen_;
  Rng rng_;
};

}  // namespace vild::il
