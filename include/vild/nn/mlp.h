#pragma once
// Multi-layer perceptron as every network of the paper uses it: 2 x 100 hidden units, tanh or relu,
// output layer initialised to PyTorch's default scaled by 0.1 with zero bias (vild_method.md §2.3).

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace vild::nn {

enum class Activation { kTanh, kRelu };

// Parses "tanh" / "relu"; throws std::invalid_argument naming the value.
Activation ParseActivation(const std::string& name);

// tanh(x) as 2 sigmoid(2x) - 1 (within 2e-7 of torch::tanh), with tanh's one-kernel backward: this LibTorch
// build's tanh kernel costs ~2.3 ns per element, 4x its sigmoid (docs/benchmarks.md). Tensors of fewer than
// 8192 elements use torch::tanh. Differentiable twice (TRPO's Fisher-vector products).
torch::Tensor Tanh(const torch::Tensor& x);

// True for one contiguous float32 CPU row (1, n) with autograd off: a rollout or evaluation step, where
// LibTorch's per-op overhead (a few µs per op) outweighs the arithmetic of these 100-unit nets, so the MLP and
// the Gaussian policy compute it with plain loops instead (same values to 1e-6).
bool IsRowInference(const torch::Tensor& x);

struct MlpOptions {
  int64_t in = 0;
  int64_t out = 0;  // 0: no output layer (a trunk for networks with several heads)
  std::vector<int64_t> hidden = {100, 100};
  Activation activation = Activation::kTanh;
  double output_scale = 0.1;  // output weights x scale, bias 0; 1.0 keeps PyTorch's default init
};

class MlpImpl : public torch::nn::Module {
 public:
  explicit MlpImpl(const MlpOptions& options);
  torch::Tensor forward(torch::Tensor x);  // (B, in) -> (B, out)
  // Hidden features only (B, hidden.back()), for networks with several heads.
  torch::Tensor Features(torch::Tensor x);
  // For a scalar-output net (out == 1): the output (B) and its gradient with respect to the input (B, in),
  // the latter written out as ordinary ops (chain rule through the layers) rather than by autograd.grad, so
  // that a loss on it (a gradient penalty) needs one plain backward pass instead of a double backward.
  struct OutputAndInputGrad {
    torch::Tensor out;   // (B)
    torch::Tensor grad;  // (B, in)
  };
  OutputAndInputGrad ForwardWithInputGrad(torch::Tensor x);
  // Forward-mode derivative along a parameter direction, without autograd: the output (B, out) and J·dtheta
  // (B, out), `dtheta` one tensor per parameters() entry (hidden weights and biases, then the output layer's).
  // TRPO's analytic Fisher-vector product needs J v once per conjugate-gradient iteration.
  struct OutputAndTangent {
    torch::Tensor out;      // (B, out)
    torch::Tensor tangent;  // (B, out)
  };
  OutputAndTangent ForwardWithTangent(const torch::Tensor& x, const std::vector<torch::Tensor>& dtheta);
  // forward(cat({left repeated R times as row blocks, right}, 1)) for left (B, dl), right (R B, in - dl): row
  // r B + i of right pairs with row i of left. The first layer is split by columns, so left's part is computed
  // once for its B rows and no gradient is formed for inputs that need none (SAC's antithetic pairs share
  // their states; a frozen critic or reward net needs the gradient with respect to the action columns only).
  torch::Tensor ForwardConcat(const torch::Tensor& left, const torch::Tensor& right);
  const MlpOptions& options() const { return options_; }

 private:
  MlpOptions options_;
  torch::nn::ModuleList hidden_;
  torch::nn::Linear output_{nullptr};
};
TORCH_MODULE(Mlp);

// Re-draws every Linear layer of `module` from `gen` with PyTorch's default init, U(+-1/sqrt(fan_in)) for weight
// and bias, because LibTorch's constructors draw from the global generator; output layers (zero bias after
// ScaleOutputLayer) get those weights x 0.1 and a zero bias again. One seed then fixes the initialisation.
void InitLinears(torch::nn::Module& module, at::Generator& gen);

// Scales a freshly initialised Linear layer's weight by `scale` and zeroes its bias.
void ScaleOutputLayer(torch::nn::Linear& layer, double scale);

// Turns off gradients for a module's parameters while in scope; gradients still flow through it to its
// inputs (SAC's actor step through the critic, VILD's q_psi step through r_phi).
class FrozenParameters {
 public:
  explicit FrozenParameters(torch::nn::Module& m) : params_(m.parameters()) {
    for (auto& p : params_) p.set_requires_grad(false);
  }
  ~FrozenParameters() {
    for (auto& p : params_) p.set_requires_grad(true);
  }
  FrozenParameters(const FrozenParameters&) = delete;
  FrozenParameters& operator=(const FrozenParameters&) = delete;

 private:
  std::vector<torch::Tensor> params_;
};

}  // namespace vild::nn
