// Golden fixtures of the numerical core (issue 32): one TRPO update, one PPO epoch and one SAC gradient step, each
// from a fixed seed's parameters on a fixed synthetic batch, compared with tests/rl/golden/ (see testing/golden.h:
// bit-identical on the fixture's BLAS kernels, 1e-3 elsewhere). A refactor of the update code that changes any
// number fails here first; VILD_WRITE_GOLDEN=1 rewrites the fixtures after an intended change.
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "../testing/golden.h"
#include "vild/env/registry.h"
#include "vild/rl/ppo.h"
#include "vild/rl/sac.h"
#include "vild/rl/trpo.h"

namespace vild::rl {
namespace {

using testing_util::DigestTensor;
using testing_util::Num;

// sin(0.37 i + 1.3 j + phase): smooth, bounded, the same on every machine. (rows, cols) f32.
torch::Tensor Wave(int64_t rows, int64_t cols, double phase) {
  const torch::Tensor i = torch::arange(rows, torch::kFloat64).unsqueeze(1);
  const torch::Tensor j = torch::arange(cols, torch::kFloat64).unsqueeze(0);
  return torch::sin(0.37 * i + 1.3 * j + phase).to(torch::kFloat32);
}

// 64 Pendulum-shaped steps (obs 3, act 1), two episodes cut by the time limit at steps 31 and 63.
OnPolicyBatch FixedBatch() {
  const int64_t t = 64;
  OnPolicyBatch b;
  b.obs = Wave(t, 3, 0.0);                     // (T, 3)
  b.actions = 0.8 * Wave(t, 1, 0.5);           // (T, 1)
  b.rewards = Wave(t, 1, 1.0).view({t}) - 1;   // (T)
  b.next_obs = Wave(t, 3, 0.37);               // (T, 3)
  b.terminated.assign(t, 0);
  b.truncated.assign(t, 0);
  b.truncated[31] = b.truncated[63] = 1;
  return b;
}

torch::Tensor Flat(const std::vector<torch::Tensor>& params) {
  std::vector<torch::Tensor> flat;
  for (const auto& p : params) flat.push_back(p.detach().flatten());
  return torch::cat(flat);
}

std::string Fixture(const std::string& name) {
  return std::string(VILD_TEST_SOURCE_DIR) + "/tests/rl/golden/" + name + ".txt";
}

TEST(GoldenCoreTest, OneTrpoUpdateOnTheFixedBatchMatchesTheFixture) {
  torch::manual_seed(0);  // nothing should depend on it; set so that a dependence shows as a mismatch, not noise
  Trpo trpo(GetEnvSpec("Pendulum-v0"), TrpoConfig{}, 3);
  const TrpoMetrics m = trpo.Update(FixedBatch());
  std::vector<std::string> out = {
      "surrogate_before " + Num(m.surrogate_before), "surrogate_after " + Num(m.surrogate_after),
      "kl " + Num(m.kl), "entropy " + Num(m.entropy), "value_loss " + Num(m.value_loss),
      "explained_variance " + Num(m.explained_variance), "step_fraction " + Num(m.step_fraction),
      "line_search_evals " + std::to_string(m.line_search_evals), "std_mean " + Num(m.std_mean)};
  DigestTensor("policy", Flat(trpo.policy()->parameters()), out);
  DigestTensor("value", Flat(trpo.value()->parameters()), out);
  testing_util::ExpectMatchesFixture(out, Fixture("trpo_update"));
}

TEST(GoldenCoreTest, OnePpoEpochOnTheFixedBatchMatchesTheFixture) {
  PpoConfig config;
  config.max_epochs = 1;
  Ppo ppo(GetEnvSpec("Pendulum-v0"), config, 3);
  const PpoMetrics m = ppo.Update(FixedBatch());
  std::vector<std::string> out = {
      "policy_loss " + Num(m.policy_loss), "value_loss " + Num(m.value_loss), "approx_kl " + Num(m.approx_kl),
      "clip_fraction " + Num(m.clip_fraction), "entropy " + Num(m.entropy),
      "explained_variance " + Num(m.explained_variance), "epochs " + std::to_string(m.epochs)};
  DigestTensor("policy", Flat(ppo.policy()->parameters()), out);
  DigestTensor("value", Flat(ppo.value()->parameters()), out);
  testing_util::ExpectMatchesFixture(out, Fixture("ppo_epoch"));
}

TEST(GoldenCoreTest, OneSacGradientStepOnTheFixedBatchMatchesTheFixture) {
  Sac sac(GetEnvSpec("Pendulum-v0"), SacConfig{}, 3);
  const OnPolicyBatch fixed = FixedBatch();  // its 64 transitions as a replay mini-batch
  ReplayBatch batch{fixed.obs, fixed.actions, fixed.rewards, fixed.next_obs, torch::ones({fixed.size()})};
  batch.mask[10] = 0;  // one terminal transition
  const SacMetrics m = sac.Update(batch);
  std::vector<std::string> out = {
      "critic_loss " + Num(m.critic_loss), "actor_loss " + Num(m.actor_loss), "ent_coef " + Num(m.ent_coef),
      "ent_coef_loss " + Num(m.ent_coef_loss), "q1_mean " + Num(m.q1_mean), "log_prob_mean " + Num(m.log_prob_mean),
      "alpha_after " + Num(sac.alpha())};
  DigestTensor("policy", Flat(sac.policy()->parameters()), out);
  DigestTensor("critic", Flat(sac.critic()->parameters()), out);
  testing_util::ExpectMatchesFixture(out, Fixture("sac_update"));
}

}  // namespace
}  // namespace vild::rl
