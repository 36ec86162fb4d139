// The regression fixture of the imitation seam: a fixed-seed VILD-TRPO and VILD-SAC run on Pendulum-v0 from the
// shipped dataset, through the same set-up path as `vild train`, gives the digest stored in tests/il/golden/:
// every progress.csv cell but the wall-clock ones, the evaluations, the learned c_k, the reward and the policy's
// greedy actions on fixed inputs. On the BLAS kernels the fixture was written with the digest must be
// bit-identical; on other kernels (which round differently) every number must agree to a relative 1e-3.
// VILD_WRITE_GOLDEN=1 rewrites the fixture (only after a change that is meant to move the numbers).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "../testing/csv.h"
#include "../testing/golden.h"
#include "vild/core/runtime.h"
#include "vild/data/dataset.h"
#include "vild/env/registry.h"
#include "vild/rl/agent.h"
#include "vild/il/run.h"
#include "vild/il/vild.h"
#include "vild/il/vild_run.h"

namespace vild::il {
namespace {

namespace fs = std::filesystem;
using testing_util::Num;

// The digest lines of one fixed run; `rl` is the inner loop.
std::vector<std::string> RunDigest(const std::string& rl) {
  const std::string dir =
      (fs::temp_directory_path() / ("vild_golden_" + rl + "_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  RunRequest req;
  req.method = "vild";
  req.rl = rl;
  req.env = "Pendulum-v0";
  req.demos = std::string(VILD_TEST_SOURCE_DIR) + "/datasets/Pendulum-v0_gaussian.h5";
  req.seed = 7;
  req.out = dir;
  req.config_dir = VILD_TEST_CONFIG_DIR;
  req.overrides = {"eval_every=1000", "eval_episodes=2", "checkpoint_every=0"};
  if (rl == "trpo") {
    req.overrides.push_back("steps=3000");
  } else {
    req.overrides.insert(req.overrides.end(), {"steps=1200", "random_steps=300", "update_after=200",
                                               "batch_size=64", "vild.batch_size=64"});
  }
  std::unique_ptr<Run> run = SetUpRun(req);
  run->Pretrain();
  run->trainer().Run();

  std::vector<std::string> out;
  std::ifstream in(dir + "/progress.csv");
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = testing_util::SplitCsvLine(line);
  for (int row = 0; std::getline(in, line); ++row) {
    const std::vector<std::string> cells = testing_util::SplitCsvLine(line);
    for (size_t i = 0; i < header.size() && i < cells.size(); ++i) {
      if (header[i] == "time/fps" || header[i] == "time/time_elapsed") continue;  // wall clock
      out.push_back("progress " + std::to_string(row) + " " + header[i] + " " + cells[i]);
    }
  }
  for (const auto& [steps, ret] : run->trainer().eval_history()) {
    out.push_back("eval " + std::to_string(steps) + " " + Num(ret));
  }
  const Vild& vild = dynamic_cast<const VildLearner&>(*run->learner()).vild();
  for (const auto& q : vild.Quality()) {
    for (size_t d = 0; d < q.c.size(); ++d) out.push_back("c " + std::to_string(q.k) + " " + std::to_string(d) + " " + Num(q.c[d]));
  }
  // The reward and the greedy policy on fixed Pendulum inputs (cos, sin, angular velocity; torque).
  const std::unique_ptr<rl::PolicyRunner> policy =
      rl::PolicyFromBytes(rl::SerializePolicy(run->trainer().agent()), GetEnvSpec("Pendulum-v0"), "final policy");
  const std::vector<std::vector<float>> obs = {{1.0f, 0.0f, 0.0f}, {-1.0f, 0.0f, 0.5f}, {0.6f, -0.8f, -3.0f}};
  for (size_t i = 0; i < obs.size(); ++i) {
    const torch::Tensor o = torch::tensor(obs[i]).view({1, 3});
    for (float a : {-1.0f, 0.0f, 0.7f}) {
      const torch::Tensor r = const_cast<Vild&>(vild).Reward(o, torch::tensor({a}).view({1, 1}));
      out.push_back("reward " + std::to_string(i) + " " + Num(a) + " " + Num(r.item<double>()));
    }
    const double o64[3] = {obs[i][0], obs[i][1], obs[i][2]};
    double act = 0.0;
    policy->ActGreedy(o64, &act);  // in the env's units, as `vild eval` acts
    out.push_back("greedy " + std::to_string(i) + " " + Num(act));
  }
  fs::remove_all(dir);
  return out;
}

std::string FixturePath(const std::string& rl) {
  return std::string(VILD_TEST_SOURCE_DIR) + "/tests/il/golden/vild_" + rl + "_pendulum.txt";
}

void ExpectMatchesFixture(const std::string& rl) { testing_util::ExpectMatchesFixture(RunDigest(rl), FixturePath(rl)); }

TEST(GoldenVildTest, TrpoPendulum3000StepsMatchesTheFixtureBitForBit) { ExpectMatchesFixture("trpo"); }
TEST(GoldenVildTest, SacPendulum1200StepsMatchesTheFixtureBitForBit) { ExpectMatchesFixture("sac"); }


// One VILD discriminator call (q_psi and omega steps, the reward step with its penalty) from the seed's parameters,
// on the shipped Pendulum demonstrations and a fixed agent batch: the call's metrics, C(k) and the reward after it.
TEST(GoldenVildTest, OneDiscriminatorCallOnAFixedBatchMatchesTheFixture) {
  const data::Dataset demos = data::LoadDataset(std::string(VILD_TEST_SOURCE_DIR) + "/datasets/Pendulum-v0_gaussian.h5");
  VildConfig config;
  config.Validate();
  Vild vild(demos, config, "trpo", 1000000, 7);
  const int64_t f = 128;
  const torch::Tensor i = torch::arange(f, torch::kFloat64).unsqueeze(1);
  const torch::Tensor obs = torch::sin(0.37 * i + 1.3 * torch::arange(3, torch::kFloat64).unsqueeze(0)).to(torch::kFloat32);  // (F, 3)
  const torch::Tensor act = (0.8 * torch::sin(0.29 * i + 0.5)).to(torch::kFloat32);  // (F, 1)
  const VildMetrics m = vild.DiscriminatorCall(obs, act, 0, 1e-4);
  std::vector<std::string> out = {
      "posterior_loss " + Num(m.posterior_loss), "posterior_std " + Num(m.posterior_std),
      "noise_loss " + Num(m.noise_loss), "reward_loss " + Num(m.reward_loss),
      "gradient_penalty " + Num(m.gradient_penalty), "demo_reward " + Num(m.demo_reward),
      "agent_reward " + Num(m.agent_reward), "is_weight_mean " + Num(m.is_weight_mean),
      "q_steps " + std::to_string(m.q_steps)};
  for (const auto& q : vild.Quality()) {
    for (size_t d = 0; d < q.c.size(); ++d) out.push_back("c " + std::to_string(q.k) + " " + std::to_string(d) + " " + Num(q.c[d]));
  }
  testing_util::DigestTensor("reward", vild.Reward(obs, act), out);
  testing_util::ExpectMatchesFixture(out, std::string(VILD_TEST_SOURCE_DIR) + "/tests/il/golden/vild_discriminator_call.txt");
}

}  // namespace
}  // namespace vild::il
