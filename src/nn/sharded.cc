#include "vild/nn/sharded.h"

#include <array>
#include <atomic>
#include <stdexcept>
#include <string>

#include "vild/env/thread_pool.h"

namespace vild::nn {

void RunShards(const Sharding& sharding, const std::function<void(int)>& fn) {
  if (sharding.shards != 1 && sharding.shards != 2) {
    throw std::invalid_argument("RunShards: shards must be 1 or 2, got " + std::to_string(sharding.shards));
  }
  auto task = [&fn](int s) {
    torch::AutoGradMode grad_on(true);  // grad mode is per thread: the worker does not inherit the caller's
    fn(s);
  };
  // One batch at a time on the pool: a nested call (from inside a shard) or a second caller finds it taken and
  // runs its shards in turn, with the same numbers and no deadlock.
  static std::atomic<bool> busy{false};
  bool expected = false;
  if (!sharding.parallel || sharding.shards == 1 || !busy.compare_exchange_strong(expected, true)) {
    for (int s = 0; s < sharding.shards; ++s) task(s);
    return;
  }
  struct Release {
    ~Release() { busy.store(false); }
  } release;
  static ThreadPool pool(2);
  pool.ParallelFor(2, task);
}

void RunConcurrently(bool parallel, const std::function<void()>& first, const std::function<void()>& second) {
  RunShards(Sharding{2, parallel}, [&](int s) { s == 0 ? first() : second(); });
}

void ForEachBalanced(bool parallel, const std::vector<int64_t>& cost, const std::function<void(size_t)>& fn) {
  const size_t n = cost.size();
  int64_t total = 0;
  for (int64_t c : cost) total += c;
  // The first run ends where its cost first reaches half of the total.
  size_t cut = 0;
  for (int64_t sum = 0; cut < n && 2 * sum < total; ++cut) sum += cost[cut];
  if (!parallel || cut == 0 || cut == n) {
    for (size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  const bool grad = torch::GradMode::is_enabled();
  RunShards(Sharding{2, true}, [&](int s) {
    torch::AutoGradMode mode(grad);  // the task runs with autograd on: restore the caller's mode
    const size_t lo = s == 0 ? 0 : cut, hi = s == 0 ? cut : n;
    for (size_t i = lo; i < hi; ++i) fn(i);
  });
}

void ForEachParameter(bool parallel, const std::vector<torch::Tensor>& params, const std::function<void(size_t)>& fn) {
  std::vector<int64_t> cost;
  for (const torch::Tensor& p : params) cost.push_back(p.numel());
  ForEachBalanced(parallel, cost, fn);
}

std::pair<int64_t, int64_t> ShardRows(int64_t n, int shard, int shards) {
  if (shards == 1) return {0, n};
  const int64_t half = n / 2;
  return shard == 0 ? std::make_pair(int64_t{0}, half) : std::make_pair(half, n);
}

void ShardedBackward(const Sharding& sharding, const std::vector<torch::Tensor>& params,
                     const std::function<torch::Tensor(int)>& loss_fn) {
  std::array<std::vector<torch::Tensor>, 2> grads;
  RunShards(sharding, [&](int s) {
    const torch::Tensor loss = loss_fn(s);  // ()
    if (!loss.requires_grad()) return;      // an empty shard (a batch of one row)
    grads[static_cast<size_t>(s)] = torch::autograd::grad({loss}, params, /*grad_outputs=*/{},
                                                          /*retain_graph=*/false, /*create_graph=*/false,
                                                          /*allow_unused=*/true);
  });
  torch::NoGradGuard no_grad;
  ForEachParameter(sharding.parallel && sharding.shards > 1, params, [&](size_t i) {
    torch::Tensor g;
    for (int s = 0; s < sharding.shards; ++s) {
      if (grads[static_cast<size_t>(s)].empty()) continue;  // that shard had no rows
      const torch::Tensor& gs = grads[static_cast<size_t>(s)][i];
      if (gs.defined()) g = g.defined() ? g + gs : gs;
    }
    torch::Tensor p = params[i];
    if (!g.defined()) g = torch::zeros_like(params[i]);
    if (g.is_view()) g = g.clone();  // the optimizers' zero_grad detaches .grad in place, which a view forbids
    p.mutable_grad() = g;
  });
}

}  // namespace vild::nn
