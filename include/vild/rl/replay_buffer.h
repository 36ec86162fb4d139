#pragma once
// Off-policy replay memory (vild_method.md §2.3 "off-policy"): a preallocated float32 ring buffer of
// transitions, sampled uniformly WITH replacement (the reference code's `random.choices`).

#include <cstdint>

#include <torch/torch.h>

namespace vild::rl {

// One uniformly drawn mini-batch of stored transitions.
struct ReplayBatch {
  torch::Tensor obs;       // (B, obs_dim) f32
  torch::Tensor action;    // (B, act_dim) f32, the agent's action in its own [-1, 1] units
  torch::Tensor reward;    // (B) f32: the stored env reward, or the reward hook's once applied
  torch::Tensor next_obs;  // (B, obs_dim) f32: s_{t+1}, the true final observation at an episode end
  torch::Tensor mask;      // (B) f32: 0 where the target must not bootstrap, 1 otherwise
  int64_t size() const { return obs.size(0); }
};

class ReplayBuffer {
 public:
  // Allocates all storage up front (untouched pages cost no memory until written).
  ReplayBuffer(int64_t capacity, int64_t obs_dim, int64_t act_dim);

  // Copies one transition into the next ring slot, overwriting the oldest once full. No heap allocation.
  void Add(const double* obs, const double* action, double reward, const double* next_obs, double mask);

  // `batch` rows drawn uniformly with replacement from the filled rows; throws std::logic_error if empty.
  // `parallel`: the rows are copied on the two update threads (nn/sharded.h), the states on one, the next states
  // on the other.
  ReplayBatch Sample(int64_t batch, at::Generator& gen, bool parallel = false) const;
  // The rows at `index` (B) int64, each in [0, size()).
  ReplayBatch Gather(const torch::Tensor& index, bool parallel = false) const;

  int64_t capacity() const { return capacity_; }
  int64_t size() const { return size_; }          // filled rows
  int64_t position() const { return position_; }  // next slot Add writes
  int64_t obs_dim() const { return obs_dim_; }
  int64_t act_dim() const { return act_dim_; }

  // Writes only the filled rows plus size and position. Load requires the same capacity and dimensions.
  void Save(torch::serialize::OutputArchive& archive) const;
  void Load(torch::serialize::InputArchive& archive);

 private:
  void CachePointers();

  int64_t capacity_;
  int64_t obs_dim_;
  int64_t act_dim_;
  int64_t size_ = 0;
  int64_t position_ = 0;
  torch::Tensor obs_;       // (capacity, obs_dim) f32
  torch::Tensor action_;    // (capacity, act_dim) f32
  torch::Tensor reward_;    // (capacity) f32
  torch::Tensor next_obs_;  // (capacity, obs_dim) f32
  torch::Tensor mask_;      // (capacity) f32
  // Raw row-major views of the tensors above, so Add writes without creating tensors.
  float* obs_data_ = nullptr;
  float* action_data_ = nullptr;
  float* reward_data_ = nullptr;
  float* next_obs_data_ = nullptr;
  float* mask_data_ = nullptr;
};

}  // namespace vild::rl
