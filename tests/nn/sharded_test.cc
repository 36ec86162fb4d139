#include "vild/nn/sharded.h"

#include <gtest/gtest.h>

#include "vild/nn/mlp.h"

namespace vild::nn {
namespace {

// The gradient of a batch mean formed as two half-batch shares: equal to the whole batch's to 1e-6 (odd and
// one-row batches included), and bit for bit the same on two threads as on one.
TEST(ShardedBackwardTest, TwoHalvesGiveTheWholeBatchGradientTo1e6OnOneOrTwoThreads) {
  Mlp net(MlpOptions{4, 1, {8, 8}, Activation::kTanh, 1.0});
  const auto params = net->parameters();
  for (const int64_t rows : {10, 11, 1}) {
    torch::manual_seed(rows);
    const torch::Tensor x = torch::randn({rows, 4});  // (rows, 4)
    for (auto& p : params) p.mutable_grad() = torch::Tensor();
    net->forward(x).pow(2).mean().backward();
    std::vector<torch::Tensor> whole;
    for (const auto& p : params) whole.push_back(p.grad().clone());
    std::vector<std::vector<torch::Tensor>> sharded;
    for (const bool parallel : {false, true}) {
      ShardedBackward(Sharding{kShards, parallel}, params, [&](int s) {
        const auto [lo, hi] = ShardRows(rows, s, kShards);
        return net->forward(x.slice(0, lo, hi)).pow(2).sum() / static_cast<double>(rows);
      });
      sharded.emplace_back();
      for (const auto& p : params) sharded.back().push_back(p.grad().clone());
    }
    for (size_t i = 0; i < params.size(); ++i) {
      EXPECT_LT((sharded[0][i] - whole[i]).abs().max().item<double>(), 1e-6) << rows << " rows, parameter " << i;
      EXPECT_TRUE(sharded[0][i].equal(sharded[1][i])) << rows << " rows, parameter " << i;
    }
  }
}

// A shard that itself runs shards (or a second caller while the pool is busy) runs them in turn, not deadlocked.
TEST(ShardedBackwardTest, NestedRunShardsRunsAllFourPiecesInTurn) {
  std::vector<int> done(4, 0);
  RunShards(Sharding{kShards, true}, [&](int outer) {
    RunShards(Sharding{kShards, true}, [&](int inner) { done[static_cast<size_t>(2 * outer + inner)] += 1; });
  });
  EXPECT_EQ(done, std::vector<int>({1, 1, 1, 1}));
}

// Every item runs once, the caller's grad mode holds on both threads, and items of one cost side go together.
TEST(ForEachBalancedTest, RunsEachOf5ItemsOnceWithTheCallersGradModeOnOneOrTwoThreads) {
  for (const bool parallel : {false, true}) {
    std::vector<int> runs(5, 0), grad_on(5, -1);
    torch::NoGradGuard no_grad;
    ForEachBalanced(parallel, {1, 1, 1, 1, 100}, [&](size_t i) {
      runs[i] += 1;
      grad_on[i] = torch::GradMode::is_enabled() ? 1 : 0;
    });
    EXPECT_EQ(runs, std::vector<int>({1, 1, 1, 1, 1})) << "parallel " << parallel;
    EXPECT_EQ(grad_on, std::vector<int>({0, 0, 0, 0, 0})) << "parallel " << parallel;
  }
  int calls = 0;
  ForEachBalanced(true, {}, [&](size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ShardedBackwardTest, ShardRowsCutsFirstHalfThenRestAndRejectsThreeShards) {
  EXPECT_EQ(ShardRows(11, 0, 2), std::make_pair(int64_t{0}, int64_t{5}));
  EXPECT_EQ(ShardRows(11, 1, 2), std::make_pair(int64_t{5}, int64_t{11}));
  EXPECT_EQ(ShardRows(11, 0, 1), std::make_pair(int64_t{0}, int64_t{11}));
  EXPECT_THROW(RunShards(Sharding{3, false}, [](int) {}), std::invalid_argument);
}

}  // namespace
}  // namespace vild::nn
