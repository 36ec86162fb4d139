#include "vild/nn/mlp.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace vild::nn {

Activation ParseActivation(const std::string& name) {
  if (name == "tanh") return Activation::kTanh;
  if (name == "relu") return Activation::kRelu;
  throw std::invalid_argument("activation '" + name + "' is unknown; expected 'tanh' or 'relu'");
}

namespace {

class SigmoidTanh : public torch::autograd::Function<SigmoidTanh> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x) {
    torch::Tensor y = torch::sigmoid(x * 2.0);  // same shape as x
    y.mul_(2.0).sub_(1.0);
    ctx->save_for_backward({y});
    return y;
  }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grad) {
    const torch::Tensor y = ctx->get_saved_variables()[0];
    return {torch::tanh_backward(grad[0], y)};  // grad * (1 - y^2)
  }
};

}  // namespace

torch::Tensor Tanh(const torch::Tensor& x) {
  // Small tensors (batch-1 rollout inference) pay per-op overhead, not per element: one kernel is cheaper there.
  return x.numel() < 8192 ? torch::tanh(x) : SigmoidTanh::apply(x);
}

void ScaleOutputLayer(torch::nn::Linear& layer, double scale) {
  torch::NoGradGuard no_grad;
  layer->weight.mul_(scale);
  layer->bias.zero_();
}

void InitLinears(torch::nn::Module& module, at::Generator& gen) {
  torch::NoGradGuard no_grad;
  for (const auto& child : module.modules(/*include_self=*/false)) {
    auto* linear = child->as<torch::nn::Linear>();
    if (linear == nullptr) continue;
    const bool output_layer = linear->bias.defined() && linear->bias.eq(0).all().item<bool>();
    const double bound = 1.0 / std::sqrt(static_cast<double>(linear->weight.size(1)));
    linear->weight.uniform_(-bound, bound, gen);
    if (!linear->bias.defined()) continue;
    if (output_layer) {
      linear->weight.mul_(0.1);
      linear->bias.zero_();
    } else {
      linear->bias.uniform_(-bound, bound, gen);
    }
  }
}


MlpImpl::MlpImpl(const MlpOptions& options) : options_(options) {
  if (options.in <= 0 || options.out < 0) {
    throw std::invalid_argument("Mlp: in must be positive and out non-negative, got in=" +
                                std::to_string(options.in) + " out=" + std::to_string(options.out));
  }
  hidden_ = register_module("hidden", torch::nn::ModuleList());
  int64_t width = options.in;
  for (int64_t h : options.hidden) {
    hidden_->push_back(torch::nn::Linear(width, h));
    width = h;
  }
  if (options.out == 0) return;  // a trunk: Features() only
  output_ = register_module("output", torch::nn::Linear(width, options.out));
  if (options.output_scale != 1.0) ScaleOutputLayer(output_, options.output_scale);
}

bool IsRowInference(const torch::Tensor& x) {
  return !torch::GradMode::is_enabled() && x.dim() == 2 && x.size(0) == 1 && x.scalar_type() == torch::kFloat32 &&
         x.is_contiguous() && x.device().is_cpu();
}

namespace {

bool IsPlainLinear(const torch::nn::LinearImpl& layer) {
  const torch::Tensor &w = layer.weight, &b = layer.bias;
  return b.defined() && w.scalar_type() == torch::kFloat32 && b.scalar_type() == torch::kFloat32 &&
         w.is_contiguous() && b.is_contiguous();
}

// y = W x + b for one row, W (out, in) row-major; eight partial sums so that the adds of a dot product overlap.
void LinearRow(const torch::nn::LinearImpl& layer, const float* x, float* y) {
  const int64_t out = layer.weight.size(0), in = layer.weight.size(1);
  const float* w = layer.weight.data_ptr<float>();
  const float* b = layer.bias.data_ptr<float>();
  for (int64_t o = 0; o < out; ++o) {
    const float* r = w + o * in;
    float s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    int64_t i = 0;
    for (; i + 8 <= in; i += 8) {
      for (int j = 0; j < 8; ++j) s[j] += r[i + j] * x[i + j];
    }
    float tail = b[o];
    for (; i < in; ++i) tail += r[i] * x[i];
    y[o] = tail + (((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7])));
  }
}

// The hidden layers (each followed by the activation), then the output layer if there is one, on one row x
// (1, in) -> (1, width). Undefined when a layer is not plain float32: the caller then takes LibTorch's path.
torch::Tensor RowForward(const torch::nn::ModuleList& hidden, const torch::nn::LinearImpl* output, Activation act,
                         const torch::Tensor& x) {
  thread_local std::vector<const torch::nn::LinearImpl*> layers;
  thread_local std::vector<float> in, out;
  layers.clear();
  for (const auto& m : *hidden) layers.push_back(m->as<torch::nn::LinearImpl>());
  if (output != nullptr) layers.push_back(output);
  for (const auto* l : layers) {
    if (l == nullptr || !IsPlainLinear(*l)) return {};
  }
  in.assign(x.data_ptr<float>(), x.data_ptr<float>() + x.size(1));
  for (size_t l = 0; l < layers.size(); ++l) {
    out.resize(static_cast<size_t>(layers[l]->weight.size(0)));
    LinearRow(*layers[l], in.data(), out.data());
    if (output == nullptr || l + 1 < layers.size()) {
      for (float& v : out) v = act == Activation::kTanh ? std::tanh(v) : std::max(v, 0.0f);
    }
    std::swap(in, out);
  }
  torch::Tensor y = torch::empty({1, static_cast<int64_t>(in.size())}, x.options());  // (1, width)
  std::copy(in.begin(), in.end(), y.data_ptr<float>());
  return y;
}

}  // namespace

torch::Tensor MlpImpl::Features(torch::Tensor x) {
  if (IsRowInference(x)) {
    torch::Tensor y = RowForward(hidden_, nullptr, options_.activation, x);
    if (y.defined()) return y;
  }
  for (const auto& layer : *hidden_) {
    x = layer->as<torch::nn::Linear>()->forward(x);
    x = options_.activation == Activation::kTanh ? Tanh(x) : torch::relu(x);
  }
  return x;
}

MlpImpl::OutputAndInputGrad MlpImpl::ForwardWithInputGrad(torch::Tensor x) {
  if (!output_ || options_.out != 1) {
    throw std::logic_error("Mlp::ForwardWithInputGrad needs a scalar output layer, got out = " +
                           std::to_string(options_.out));
  }
  const bool tanh = options_.activation == Activation::kTanh;
  std::vector<torch::Tensor> slopes;  // act'(z_l) per hidden layer: (B, H_l)
  for (const auto& layer : *hidden_) {
    const torch::Tensor z = layer->as<torch::nn::Linear>()->forward(x);  // (B, H_l)
    x = tanh ? Tanh(z) : torch::relu(z);
    slopes.push_back(tanh ? 1 - x * x : (z > 0).to(z.scalar_type()));
  }
  OutputAndInputGrad r;
  r.out = output_->forward(x).squeeze(1);                               // (B)
  torch::Tensor g = output_->weight.expand({x.size(0), x.size(1)});  // (B, H_L): d out / d h_L
  for (size_t l = slopes.size(); l-- > 0;) {
    g = torch::mm(g * slopes[l], hidden_[l]->as<torch::nn::Linear>()->weight);  // (B, in_l)
  }
  r.grad = g;  // (B, in)
  return r;
}

MlpImpl::OutputAndTangent MlpImpl::ForwardWithTangent(const torch::Tensor& x, const std::vector<torch::Tensor>& dtheta) {
  const size_t layers = hidden_->size() + (output_ ? 1 : 0);
  if (dtheta.size() != 2 * layers) {
    throw std::invalid_argument("Mlp::ForwardWithTangent: expected " + std::to_string(2 * layers) +
                                " tangents (weight and bias per layer), got " + std::to_string(dtheta.size()));
  }
  torch::NoGradGuard no_grad;
  const bool tanh = options_.activation == Activation::kTanh;
  torch::Tensor h = x, dh;  // (B, width); dh undefined: the input does not move
  auto linear = [&](const torch::nn::LinearImpl& l, size_t i, torch::Tensor& z, torch::Tensor& dz) {
    z = torch::addmm(l.bias, h, l.weight.t());                  // (B, out_l)
    dz = torch::addmm(dtheta[2 * i + 1], h, dtheta[2 * i].t());  // dW h + db: (B, out_l)
    if (dh.defined()) dz.addmm_(dh, l.weight.t());               // + W dh
  };
  torch::Tensor z, dz;
  for (size_t i = 0; i < hidden_->size(); ++i) {
    linear(*hidden_[i]->as<torch::nn::Linear>(), i, z, dz);
    h = tanh ? Tanh(z) : torch::relu(z);
    dh = tanh ? (1 - h * h) * dz : (z > 0).to(z.scalar_type()) * dz;
  }
  if (!output_) return {h, dh.defined() ? dh : torch::zeros_like(h)};
  linear(*output_, hidden_->size(), z, dz);
  return {z, dz};
}

torch::Tensor MlpImpl::ForwardConcat(const torch::Tensor& left, const torch::Tensor& right) {
  const int64_t b = left.size(0), dl = left.size(1), dr = right.size(1);
  if (hidden_->is_empty() || dl + dr != options_.in || b == 0 || right.size(0) % b != 0) {
    throw std::invalid_argument("Mlp::ForwardConcat: left (" + std::to_string(b) + ", " + std::to_string(dl) +
                                ") and right (" + std::to_string(right.size(0)) + ", " + std::to_string(dr) +
                                ") do not make (R x left rows, " + std::to_string(options_.in) +
                                ") inputs for a net with a hidden layer");
  }
  const auto& first = *hidden_[0]->as<torch::nn::Linear>();
  const int64_t reps = right.size(0) / b, width = first.weight.size(0);
  const torch::Tensor z_left = torch::addmm(first.bias, left, first.weight.narrow(1, 0, dl).t());  // (B, H)
  const torch::Tensor z_right = torch::mm(right, first.weight.narrow(1, dl, dr).t());             // (R B, H)
  torch::Tensor x = (z_right.view({reps, b, width}) + z_left.unsqueeze(0)).view({reps * b, width});  // (R B, H)
  const bool tanh = options_.activation == Activation::kTanh;
  x = tanh ? Tanh(x) : torch::relu(x);
  for (size_t l = 1; l < hidden_->size(); ++l) {
    x = hidden_[l]->as<torch::nn::Linear>()->forward(x);
    x = tanh ? Tanh(x) : torch::relu(x);
  }
  return output_ ? output_->forward(x) : x;
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
  if (IsRowInference(x)) {
    torch::Tensor y = RowForward(hidden_, output_ ? output_.get() : nullptr, options_.activation, x);
    if (y.defined()) return y;
  }
  x = Features(std::move(x));
  return output_ ? output_->forward(x) : x;
}

}  // namespace vild::nn
