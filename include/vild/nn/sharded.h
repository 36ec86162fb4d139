#pragma once
// Two-way parallelism for the updates. Off-policy (SAC, VILD-SAC): a batch is cut into two halves whose losses
// and gradients are formed independently, on two threads when both cores are free, and summed in a fixed order;
// the numbers depend on the cut, never on the threads. On-policy (TRPO, PPO): the value net's and the policy's
// steps are independent and run side by side.

#include <functional>
#include <vector>

#include <torch/torch.h>

namespace vild::nn {

inline constexpr int kShards = 2;  // the off-policy updates' halves

// How a batch is cut: `shards` (1 or 2) parts, run on the process's update thread pool (the caller plus one
// worker) when `parallel` and shards is 2, else in turn.
struct Sharding {
  int shards = 1;
  bool parallel = false;
};

// Runs fn(0) … fn(shards - 1), each with autograd on. A call made while the pool is busy (nested inside a shard,
// or from another thread) runs its shards in turn.
void RunShards(const Sharding& sharding, const std::function<void(int)>& fn);

// Runs two independent pieces of an update (no shared mutable state, no shared generator): side by side on the
// same pool when `parallel`, else first, then second. Either way the numbers are those of running them in turn.
void RunConcurrently(bool parallel, const std::function<void()>& first, const std::function<void()>& second);

// Runs fn(i) for i in [0, cost.size()), cut into two runs of consecutive items of about equal total cost, one on
// each update thread when `parallel` (else in order), with the caller's grad mode. For independent per-item work
// (an optimizer step or a soft update per parameter): the numbers are those of running them in turn.
void ForEachBalanced(bool parallel, const std::vector<int64_t>& cost, const std::function<void(size_t)>& fn);
// ForEachBalanced over params, each costing its element count.
void ForEachParameter(bool parallel, const std::vector<torch::Tensor>& params, const std::function<void(size_t)>& fn);

// Rows [begin, end) of shard s of n rows cut into `shards` parts: the first half, then the rest.
std::pair<int64_t, int64_t> ShardRows(int64_t n, int shard, int shards);

// The gradients of the sum of loss_fn(s) over the shards with respect to `params`, each loss and its gradient
// formed on its shard's thread (loss_fn(s) must already carry its share of the batch mean), summed in shard
// order into params' .grad (ready for an optimizer step).
void ShardedBackward(const Sharding& sharding, const std::vector<torch::Tensor>& params,
                     const std::function<torch::Tensor(int)>& loss_fn);

}  // namespace vild::nn
