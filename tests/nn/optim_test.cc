#include "vild/nn/optim.h"

#include <gtest/gtest.h>

#include <sstream>

#include "vild/nn/mlp.h"

namespace vild::nn {
namespace {

// Two copies of one net, one stepped by torch::optim::Adam and one by FusedAdam on the same gradients.
struct Twins {
  Mlp a{MlpOptions{5, 3, {16, 16}, Activation::kTanh, 0.1}};
  Mlp b{MlpOptions{5, 3, {16, 16}, Activation::kTanh, 0.1}};
  Twins() {
    torch::NoGradGuard no_grad;
    const auto pa = a->parameters(), pb = b->parameters();
    for (size_t i = 0; i < pa.size(); ++i) pb[i].copy_(pa[i]);
  }
  // One step of each optimiser on the loss of a random batch (the same batch for both nets).
  static void Step(Mlp& net, torch::optim::Optimizer& opt, const torch::Tensor& x) {
    opt.zero_grad();
    net->forward(x).pow(2).mean().backward();
    opt.step();
  }
  double MaxDifference() const {
    double worst = 0.0;
    const auto pa = a->parameters(), pb = b->parameters();
    for (size_t i = 0; i < pa.size(); ++i) worst = std::max(worst, (pa[i] - pb[i]).abs().max().item<double>());
    return worst;
  }
};

TEST(FusedAdamTest, FollowsTorchAdamTo1e6Over200Steps) {
  Twins t;
  const torch::Tensor start = t.b->parameters()[0].detach().clone();
  torch::optim::Adam reference(t.a->parameters(), torch::optim::AdamOptions(3e-3));
  FusedAdam fused(t.b->parameters(), torch::optim::AdamOptions(3e-3));
  torch::manual_seed(0);
  for (int step = 0; step < 200; ++step) {
    const torch::Tensor x = torch::randn({32, 5});  // (32, 5)
    Twins::Step(t.a, reference, x);
    Twins::Step(t.b, fused, x);
  }
  EXPECT_LT(t.MaxDifference(), 1e-6);
  // The steps moved the parameters by more than 1e-2, far beyond the tolerance: a wrong update would be seen.
  EXPECT_GT((t.b->parameters()[0] - start).abs().max().item<double>(), 1e-2);
}

// The per-parameter passes split over the two update threads change nothing: bit for bit the serial step.
TEST(FusedAdamTest, ParallelPassesEqualSerialBitForBitOver50Steps) {
  Twins t;
  FusedAdam serial(t.a->parameters(), torch::optim::AdamOptions(3e-3));
  FusedAdam parallel(t.b->parameters(), torch::optim::AdamOptions(3e-3), /*parallel=*/true);
  torch::manual_seed(1);
  for (int step = 0; step < 50; ++step) {
    const torch::Tensor x = torch::randn({32, 5});  // (32, 5)
    Twins::Step(t.a, serial, x);
    Twins::Step(t.b, parallel, x);
  }
  EXPECT_EQ(t.MaxDifference(), 0.0);
}

TEST(FusedAdamTest, MovesParametersLikeAdamOnTheFirstStepByLrTimesSignOfTheGradient) {
  // After one step from zero moments Adam moves each entry by lr * g / (|g| + eps): -lr * sign(g).
  torch::Tensor p = torch::tensor({1.0f, -2.0f, 3.0f}).requires_grad_();
  FusedAdam opt({p}, torch::optim::AdamOptions(0.1));
  (p * torch::tensor({2.0f, -0.5f, 0.0f})).sum().backward();
  opt.step();
  EXPECT_NEAR(p[0].item<double>(), 0.9, 1e-6);
  EXPECT_NEAR(p[1].item<double>(), -1.9, 1e-6);
  EXPECT_NEAR(p[2].item<double>(), 3.0, 1e-6);  // zero gradient: no move
}

TEST(FusedAdamTest, StateSavedByFusedLoadsIntoTorchAdamAndBothContinueAlikeTo1e6) {
  Twins t;
  FusedAdam fused(t.b->parameters(), torch::optim::AdamOptions(1e-2));
  torch::manual_seed(1);
  for (int step = 0; step < 20; ++step) Twins::Step(t.b, fused, torch::randn({16, 5}));
  {
    torch::NoGradGuard no_grad;
    const auto pa = t.a->parameters(), pb = t.b->parameters();
    for (size_t i = 0; i < pa.size(); ++i) pa[i].copy_(pb[i]);
  }
  std::stringstream buffer;
  {
    torch::serialize::OutputArchive out;
    fused.save(out);
    out.save_to(buffer);
  }
  torch::optim::Adam reference(t.a->parameters(), torch::optim::AdamOptions(1e-2));
  {
    torch::serialize::InputArchive in;
    in.load_from(buffer);
    reference.load(in);
  }
  for (int step = 0; step < 20; ++step) {
    const torch::Tensor x = torch::randn({16, 5});  // (16, 5)
    Twins::Step(t.a, reference, x);
    Twins::Step(t.b, fused, x);
  }
  // Without the loaded moments (fresh Adam) the first steps would be lr * sign(g) = 1e-2 apart from these.
  EXPECT_LT(t.MaxDifference(), 1e-6);
}

TEST(FusedAdamTest, DoubleParameterFallsBackToTorchAdamAndStillMoves) {
  torch::Tensor p32 = torch::ones({3}).requires_grad_();
  torch::Tensor p64 = torch::ones({3}, torch::kFloat64).requires_grad_();
  FusedAdam opt({p32, p64}, torch::optim::AdamOptions(0.1));
  (p32.sum() + p64.sum()).backward();
  opt.step();
  EXPECT_NEAR(p32[0].item<double>(), 0.9, 1e-6);
  EXPECT_NEAR(p64[0].item<double>(), 0.9, 1e-9);
  EXPECT_TRUE(p32.grad().defined());  // the fused parameter's gradient is back in place after the fallback
}

}  // namespace
}  // namespace vild::nn
