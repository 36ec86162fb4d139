#include "vild/nn/optim.h"

#include "vild/nn/sharded.h"

#include <cmath>
#include <string>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace vild::nn {

FusedAdam::FusedAdam(std::vector<torch::Tensor> params, torch::optim::AdamOptions options, bool parallel)
    : torch::optim::Adam(std::move(params), std::move(options)), parallel_(parallel) {}

namespace {

bool Fusable(const torch::Tensor& p, const torch::optim::AdamOptions& options) {
  const torch::Tensor& g = p.grad();
  return options.weight_decay() == 0 && !options.amsgrad() && p.device().is_cpu() &&
         p.scalar_type() == torch::kFloat32 && g.scalar_type() == torch::kFloat32 && !g.is_sparse() &&
         p.is_contiguous() && g.is_contiguous() && g.numel() == p.numel();
}

// One parameter's update: its buffers and the step's constants.
struct AdamPass {
  float* param;
  const float* grad;
  float* m;
  float* v;
  int64_t n;
  float b1, one_minus_b1, b2, one_minus_b2, sqrt_bc2, eps, step_size;
};

// p -= lr / bc1 * m / (sqrt(v) / sqrt(bc2) + eps), as torch::optim::Adam, in one pass.
void Run(const AdamPass& a) {
  float* __restrict__ param = a.param;
  const float* __restrict__ grad = a.grad;
  float* __restrict__ m = a.m;
  float* __restrict__ v = a.v;
  int64_t i = 0;
#if defined(__SSE2__)
  // Four lanes at a time: std::sqrt keeps a scalar loop scalar (errno), the SSE2 square root does not.
  const __m128 vb1 = _mm_set1_ps(a.b1), vb1c = _mm_set1_ps(a.one_minus_b1), vb2 = _mm_set1_ps(a.b2),
               vb2c = _mm_set1_ps(a.one_minus_b2), vbc2 = _mm_set1_ps(a.sqrt_bc2), veps = _mm_set1_ps(a.eps),
               vstep = _mm_set1_ps(a.step_size);
  for (; i + 4 <= a.n; i += 4) {
    const __m128 g = _mm_loadu_ps(grad + i);
    const __m128 mi = _mm_add_ps(_mm_mul_ps(vb1, _mm_loadu_ps(m + i)), _mm_mul_ps(vb1c, g));
    const __m128 vi = _mm_add_ps(_mm_mul_ps(vb2, _mm_loadu_ps(v + i)), _mm_mul_ps(_mm_mul_ps(vb2c, g), g));
    const __m128 denom = _mm_add_ps(_mm_div_ps(_mm_sqrt_ps(vi), vbc2), veps);
    _mm_storeu_ps(m + i, mi);
    _mm_storeu_ps(v + i, vi);
    _mm_storeu_ps(param + i, _mm_sub_ps(_mm_loadu_ps(param + i), _mm_div_ps(_mm_mul_ps(vstep, mi), denom)));
  }
#endif
  for (; i < a.n; ++i) {
    const float g = grad[i];
    m[i] = a.b1 * m[i] + a.one_minus_b1 * g;
    v[i] = a.b2 * v[i] + a.one_minus_b2 * g * g;
    param[i] -= a.step_size * m[i] / (std::sqrt(v[i]) / a.sqrt_bc2 + a.eps);
  }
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
  std::vector<AdamPass> passes;
  std::vector<int64_t> cost;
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
      passes.push_back(AdamPass{p.data_ptr<float>(), p.grad().data_ptr<float>(), state.exp_avg().data_ptr<float>(),
                                state.exp_avg_sq().data_ptr<float>(), p.numel(), static_cast<float>(beta1),
                                static_cast<float>(1 - beta1), static_cast<float>(beta2),
                                static_cast<float>(1 - beta2), static_cast<float>(std::sqrt(bias_correction2)),
                                static_cast<float>(options.eps()),
                                static_cast<float>(options.lr() / bias_correction1)});
      cost.push_back(p.numel());
    }
  }
  // The state is found or made above, in turn; the element passes are independent of each other.
  ForEachBalanced(parallel_, cost, [&](size_t i) { Run(passes[i]); });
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
