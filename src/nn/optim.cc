#include "vild/nn/optim.h"

#include <cmath>
#include <string>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace vild::nn {

FusedAdam::FusedAdam(std::vector<torch::Tensor> params, torch::optim::AdamOptions options)
    : torch::optim::Adam(std::move(params), std::move(options)) {}

namespace {

bool Fusable(const torch::Tensor& p, const torch::optim::AdamOptions& options) {
  const torch::Tensor& g = p.grad();
  return options.weight_decay() == 0 && !options.amsgrad() && p.device().is_cpu() &&
         p.scalar_type() == torch::kFloat32 && g.scalar_type() == torch::kFloat32 && !g.is_sparse() &&
         p.is_contiguous() && g.is_contiguous() && g.numel() == p.numel();
}

}  // namespace

torch::Tensor FusedAdam::step(LossClosure closure) {
  torch::NoGradGuard no_grad;
  torch::Tensor loss;
  if (closure != nullptr) {
    at::AutoGradMode enable_grad(true);
    loss = closure();
  }
  bool fallback = false;
  for (auto& group : param_groups()) {
    const auto& options = static_cast<const torch::optim::AdamOptions&>(group.options());
    for (auto& p : group.params()) {
      if (!p.grad().defined()) continue;
      if (!Fusable(p, options)) {
        fallback = true;
        continue;
      }
      // State keyed as torch::optim::Adam keys it, so save/load and a switch of class keep it.
      const std::string key = c10::guts::to_string(p.unsafeGetTensorImpl());
      auto it = state_.find(key);
      if (it == state_.end()) {
        auto fresh = std::make_unique<torch::optim::AdamParamState>();
        fresh->step(0);
        fresh->exp_avg(torch::zeros_like(p, torch::MemoryFormat::Contiguous));
        fresh->exp_avg_sq(torch::zeros_like(p, torch::MemoryFormat::Contiguous));
        it = state_.emplace(key, std::move(fresh)).first;
      }
      auto& state = static_cast<torch::optim::AdamParamState&>(*it->second);
      if (!state.exp_avg().is_contiguous() || !state.exp_avg_sq().is_contiguous()) {
        state.exp_avg(state.exp_avg().contiguous());
        state.exp_avg_sq(state.exp_avg_sq().contiguous());
      }
      state.step(state.step() + 1);
      const double beta1 = std::get<0>(options.betas()), beta2 = std::get<1>(options.betas());
      const double bias_correction1 = 1 - std::pow(beta1, static_cast<double>(state.step()));
      const double bias_correction2 = 1 - std::pow(beta2, static_cast<double>(state.step()));
      // p -= lr / bc1 * m / (sqrt(v) / sqrt(bc2) + eps), as torch::optim::Adam, in one pass.
      const float b1 = static_cast<float>(beta1), one_minus_b1 = static_cast<float>(1 - beta1);
      const float b2 = static_cast<float>(beta2), one_minus_b2 = static_cast<float>(1 - beta2);
      const float sqrt_bc2 = static_cast<float>(std::sqrt(bias_correction2));
      const float eps = static_cast<float>(options.eps());
      const float step_size = static_cast<float>(options.lr() / bias_correction1);
      float* __restrict__ param = p.data_ptr<float>();
      const float* __restrict__ grad = p.grad().data_ptr<float>();
      float* __restrict__ m = state.exp_avg().data_ptr<float>();
      float* __restrict__ v = state.exp_avg_sq().data_ptr<float>();
      const int64_t n = p.numel();
      int64_t i = 0;
#if defined(__SSE2__)
      // Four lanes at a time: std::sqrt keeps a scalar loop scalar (errno), the SSE2 square root does not.
      const __m128 vb1 = _mm_set1_ps(b1), vb1c = _mm_set1_ps(one_minus_b1), vb2 = _mm_set1_ps(b2),
                   vb2c = _mm_set1_ps(one_minus_b2), vbc2 = _mm_set1_ps(sqrt_bc2), veps = _mm_set1_ps(eps),
                   vstep = _mm_set1_ps(step_size);
      for (; i + 4 <= n; i += 4) {
        const __m128 g = _mm_loadu_ps(grad + i);
        const __m128 mi = _mm_add_ps(_mm_mul_ps(vb1, _mm_loadu_ps(m + i)), _mm_mul_ps(vb1c, g));
        const __m128 vi = _mm_add_ps(_mm_mul_ps(vb2, _mm_loadu_ps(v + i)), _mm_mul_ps(_mm_mul_ps(vb2c, g), g));
        const __m128 denom = _mm_add_ps(_mm_div_ps(_mm_sqrt_ps(vi), vbc2), veps);
        _mm_storeu_ps(m + i, mi);
        _mm_storeu_ps(v + i, vi);
        _mm_storeu_ps(param + i, _mm_sub_ps(_mm_loadu_ps(param + i), _mm_div_ps(_mm_mul_ps(vstep, mi), denom)));
      }
#endif
      for (; i < n; ++i) {
        const float g = grad[i];
        m[i] = b1 * m[i] + one_minus_b1 * g;
        v[i] = b2 * v[i] + one_minus_b2 * g * g;
        param[i] -= step_size * m[i] / (std::sqrt(v[i]) / sqrt_bc2 + eps);
      }
    }
  }
  if (fallback) {
    // Only the parameters left out above: hide the fused ones' gradients from the base step for this call.
    std::vector<std::pair<torch::Tensor, torch::Tensor>> hidden;
    for (auto& group : param_groups()) {
      const auto& options = static_cast<const torch::optim::AdamOptions&>(group.options());
      for (auto& p : group.params()) {
        if (p.grad().defined() && Fusable(p, options)) {
          hidden.emplace_back(p, p.grad());
          p.mutable_grad() = torch::Tensor();
        }
      }
    }
    torch::optim::Adam::step();
    for (auto& [p, g] : hidden) p.mutable_grad() = g;
  }
  return loss;
}

}  // namespace vild::nn
