#include "vild/nn/mlp.h"

#include <cmath>
#include <stdexcept>

namespace vild::nn {

Activation ParseActivation(const std::string& name) {
  if (name == "tanh") return Activation::kTanh;
  if (name == "relu") return Activation::kRelu;
  throw std::invalid_argument("activation '" + name + "' is unknown; expected 'tanh' or 'relu'");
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

torch::Tensor MlpImpl::Features(torch::Tensor x) {
  for (const auto& layer : *hidden_) {
    x = layer->as<torch::nn::Linear>()->forward(x);
    x = options_.activation == Activation::kTanh ? torch::tanh(x) : torch::relu(x);
  }
  return x;
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
  x = Features(std::move(x));
  return output_ ? output_->forward(x) : x;
}

}  // namespace vild::nn
