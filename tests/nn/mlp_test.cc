#include "vild/nn/mlp.h"

#include <gtest/gtest.h>

namespace vild::nn {
namespace {

// The sigmoid form of tanh: values, first and second derivatives of torch::tanh on [-20, 20].
TEST(TanhTest, MatchesTorchTanhTo2e7WithItsFirstAndSecondDerivatives) {
  const torch::Tensor x = torch::linspace(-20, 20, 4001).requires_grad_(true);  // (4001)
  const torch::Tensor y = Tanh(x);
  const torch::Tensor ref = torch::tanh(x.detach());
  EXPECT_LT((y.detach() - ref).abs().max().item<double>(), 2e-7);
  const torch::Tensor dy = torch::autograd::grad({y.sum()}, {x}, {}, true, /*create_graph=*/true)[0];
  EXPECT_LT((dy.detach() - (1 - ref * ref)).abs().max().item<double>(), 1e-6);
  const torch::Tensor d2y = torch::autograd::grad({dy.sum()}, {x})[0];
  EXPECT_LT((d2y - (-2 * ref * (1 - ref * ref))).abs().max().item<double>(), 1e-6);
}

class InputGradTest : public testing::TestWithParam<Activation> {};

Mlp MakeNet(Activation activation) {
  Mlp net(MlpOptions{7, 1, {5, 4}, activation, 0.1});
  auto gen = at::detail::createCPUGenerator(3);
  InitLinears(*net, gen);
  torch::NoGradGuard no_grad;
  for (auto& p : net->parameters()) p.mul_(10.0);  // weights of order 1, so the slopes differ from 1 and 0
  return net;
}

// The chain-rule gradient equals autograd's d out / d x to 1e-6 on every row.
TEST_P(InputGradTest, EqualsAutogradInputGradientTo1e6) {
  Mlp net = MakeNet(GetParam());
  const torch::Tensor x = torch::randn({6, 7}).requires_grad_(true);  // (6, 7)
  const torch::Tensor expected = torch::autograd::grad({net->forward(x).sum()}, {x})[0];                   // (6, 7)
  const auto r = net->ForwardWithInputGrad(x.detach());
  ASSERT_EQ(r.grad.sizes(), expected.sizes());
  EXPECT_LT((r.grad - expected).abs().max().item<double>(), 1e-6);
  EXPECT_LT((r.out - net->forward(x.detach()).squeeze(1)).abs().max().item<double>(), 1e-7);
}

// A gradient penalty built on it gives the same parameter gradients as the double backward through
// autograd.grad(create_graph = true), to 1e-5 relative.
TEST_P(InputGradTest, PenaltyParameterGradientsEqualDoubleBackwardTo1e5) {
  Mlp net = MakeNet(GetParam());
  const torch::Tensor x = torch::randn({6, 7});  // (6, 7)
  auto penalty = [](const torch::Tensor& g) { return (g.norm(2, 1) - 1).pow(2).mean(); };

  const torch::Tensor xr = x.clone().requires_grad_(true);
  const torch::Tensor g_auto = torch::autograd::grad({net->forward(xr).sum()}, {xr}, {}, true, true)[0];
  net->zero_grad();
  penalty(g_auto).backward();
  std::vector<torch::Tensor> expected;
  for (const auto& p : net->parameters()) {  // the output bias does not reach the input gradient: no grad
    expected.push_back(p.grad().defined() ? p.grad().clone() : torch::zeros_like(p));
  }

  net->zero_grad();
  penalty(net->ForwardWithInputGrad(x).grad).backward();
  const auto params = net->parameters();
  for (size_t i = 0; i < params.size(); ++i) {
    const torch::Tensor got = params[i].grad().defined() ? params[i].grad() : torch::zeros_like(params[i]);
    const double scale = std::max(1e-3, expected[i].abs().max().item<double>());
    EXPECT_LT((got - expected[i]).abs().max().item<double>() / scale, 1e-5) << "parameter " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Activations, InputGradTest, testing::Values(Activation::kTanh, Activation::kRelu));

TEST(InputGradTest, RejectsANetWithoutScalarOutput) {
  Mlp trunk(MlpOptions{3, 0, {4}, Activation::kTanh, 0.1});
  EXPECT_THROW(trunk->ForwardWithInputGrad(torch::zeros({2, 3})), std::logic_error);
}

}  // namespace
}  // namespace vild::nn

namespace vild::nn {
namespace {

// One row without autograd takes the plain-loop path; two rows take LibTorch's. Both must give the same net.
TEST(RowInferenceTest, OneRowEqualsLibTorchsBatchedForwardTo1e6ForTanhReluAndTrunks) {
  torch::manual_seed(3);
  for (const Activation act : {Activation::kTanh, Activation::kRelu}) {
    for (const int64_t out : {int64_t{6}, int64_t{0}}) {
      Mlp net(MlpOptions{17, out, {100, 100}, act, out > 0 ? 0.1 : 1.0});
      const torch::Tensor x = torch::randn({1, 17});  // (1, 17)
      torch::NoGradGuard no_grad;
      const torch::Tensor row = out > 0 ? net->forward(x) : net->Features(x);                       // (1, W)
      const torch::Tensor two = out > 0 ? net->forward(x.repeat({2, 1})) : net->Features(x.repeat({2, 1}));  // (2, W)
      ASSERT_EQ(row.sizes(), two.slice(0, 0, 1).sizes());
      EXPECT_LT((row - two.slice(0, 0, 1)).abs().max().item<double>(), 1e-6) << "out " << out;
    }
  }
}

TEST(RowInferenceTest, PredicateAcceptsOnlyOneContiguousFloatRowWithoutGrad) {
  const torch::Tensor row = torch::randn({1, 5});  // (1, 5)
  EXPECT_FALSE(IsRowInference(row)) << "autograd on";
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(IsRowInference(row));
  EXPECT_FALSE(IsRowInference(torch::randn({2, 5}))) << "2 rows";
  EXPECT_FALSE(IsRowInference(torch::randn({5}))) << "1-d";
  EXPECT_FALSE(IsRowInference(row.to(torch::kFloat64))) << "float64";
  EXPECT_FALSE(IsRowInference(torch::randn({5, 2}).t().slice(0, 0, 1))) << "strided row";
}

TEST(RowInferenceTest, OneRowWithAutogradStillBuildsTheGraph) {
  Mlp net(MlpOptions{3, 2, {8}, Activation::kTanh, 0.1});
  EXPECT_TRUE(net->forward(torch::randn({1, 3})).requires_grad());
}

// ForwardConcat(left, right) = forward(cat(left repeated R times, right)): output to 1e-6 and gradients for the
// parameters and for right (frozen-net use) to 1e-5, relative, with R = 2 (antithetic pairs) and R = 1.
TEST(ForwardConcatTest, EqualsForwardOfTheRepeatedConcatTo1e6WithGradientsTo1e5) {
  torch::manual_seed(8);
  for (const Activation act : {Activation::kTanh, Activation::kRelu}) {
    Mlp net = MakeNet(act);
    for (const int64_t reps : {1, 2}) {
      const torch::Tensor left = torch::randn({3, 5});                               // (3, 5)
      const torch::Tensor right = torch::randn({3 * reps, 2}).requires_grad_(true);  // (3R, 2)
      const torch::Tensor expected = net->forward(torch::cat({left.repeat({reps, 1}), right}, 1));  // (3R, 1)
      const torch::Tensor got = net->ForwardConcat(left, right);
      ASSERT_EQ(got.sizes(), expected.sizes()) << "R = " << reps;
      const double out_scale = std::max(1.0, expected.abs().max().item<double>());  // weights x10: outputs of order 10
      EXPECT_LT((got - expected).abs().max().item<double>() / out_scale, 1e-6) << "R = " << reps;
      const auto params = net->parameters();
      std::vector<torch::Tensor> inputs(params.begin(), params.end());
      inputs.push_back(right);
      const auto g_expected = torch::autograd::grad({(expected * expected).sum()}, inputs);
      const auto g_got = torch::autograd::grad({(got * got).sum()}, inputs);
      for (size_t i = 0; i < inputs.size(); ++i) {
        const double scale = std::max(1e-3, g_expected[i].abs().max().item<double>());
        EXPECT_LT((g_got[i] - g_expected[i]).abs().max().item<double>() / scale, 1e-5)
            << "R = " << reps << ", input " << i;
      }
    }
  }
}

TEST(ForwardConcatTest, RejectsRowsThatAreNotAMultipleAndWrongWidths) {
  Mlp net(MlpOptions{7, 1, {4}, Activation::kRelu, 0.1});
  EXPECT_THROW(net->ForwardConcat(torch::zeros({2, 5}), torch::zeros({3, 2})), std::invalid_argument);
  EXPECT_THROW(net->ForwardConcat(torch::zeros({2, 5}), torch::zeros({4, 3})), std::invalid_argument);
}

}  // namespace
}  // namespace vild::nn
