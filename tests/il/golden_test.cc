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
#include "vild/core/runtime.h"
#include "vild/env/registry.h"
#include "vild/rl/agent.h"
#include "vild/il/run.h"
#include "vild/il/vild_run.h"

namespace vild::il {
namespace {

namespace fs = std::filesystem;

std::string Num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", x);
  return buf;
}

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

// A digest line's trailing number, if it has one.
bool TrailingNumber(const std::string& line, std::string* prefix, double* value) {
  const size_t sp = line.rfind(' ');
  if (sp == std::string::npos) return false;
  const std::string tail = line.substr(sp + 1);
  char* end = nullptr;
  *value = std::strtod(tail.c_str(), &end);
  if (tail.empty() || end != tail.c_str() + tail.size()) return false;
  *prefix = line.substr(0, sp);
  return true;
}

void ExpectMatchesFixture(const std::string& rl) {
  const std::vector<std::string> got = RunDigest(rl);
  const std::string path = FixturePath(rl);
  const std::string blas = "blas " + BlasCore();
  if (std::getenv("VILD_WRITE_GOLDEN") != nullptr) {
    fs::create_directories(fs::path(path).parent_path());
    std::ofstream out(path, std::ios::trunc);
    out << blas << "\n";
    for (const auto& l : got) out << l << "\n";
    GTEST_SKIP() << "wrote " << path;
  }
  std::ifstream in(path);
  ASSERT_TRUE(in) << "missing fixture " << path << " (VILD_WRITE_GOLDEN=1 writes it)";
  std::string fixture_blas;
  std::getline(in, fixture_blas);
  std::vector<std::string> want;
  for (std::string l; std::getline(in, l);) want.push_back(l);
  ASSERT_EQ(got.size(), want.size());
  const bool exact = fixture_blas == blas;
  if (!exact) std::printf("  fixture written with %s, this machine has %s: comparing to 1e-3\n", fixture_blas.c_str(), blas.c_str());
  for (size_t i = 0; i < want.size(); ++i) {
    if (exact) {
      EXPECT_EQ(got[i], want[i]) << "digest line " << i;
      continue;
    }
    std::string pg, pw;
    double vg = 0, vw = 0;
    if (TrailingNumber(got[i], &pg, &vg) && TrailingNumber(want[i], &pw, &vw)) {
      EXPECT_EQ(pg, pw);
      EXPECT_NEAR(vg, vw, 1e-3 * std::max(1.0, std::abs(vw))) << got[i] << " vs " << want[i];
    } else {
      EXPECT_EQ(got[i], want[i]) << "digest line " << i;
    }
  }
}

TEST(GoldenVildTest, TrpoPendulum3000StepsMatchesTheFixtureBitForBit) { ExpectMatchesFixture("trpo"); }
TEST(GoldenVildTest, SacPendulum1200StepsMatchesTheFixtureBitForBit) { ExpectMatchesFixture("sac"); }

}  // namespace
}  // namespace vild::il
