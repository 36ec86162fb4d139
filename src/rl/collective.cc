// Reductions across data-parallel workers (vild/rl/collective.h).
#include "vild/rl/collective.h"

#include <algorithm>
#include <cmath>

#include "vild/nn/policies.h"

namespace vild::rl {

namespace {
bool Parallel(Collective* c) { return c != nullptr && c->size() > 1; }
}  // namespace

double Sum(Collective* c, double v) {
  if (Parallel(c)) c->SumInPlace(&v, 1);
  return v;
}

torch::Tensor Sum(Collective* c, const torch::Tensor& t) {
  if (!Parallel(c)) return t;
  torch::Tensor buf = t.detach().to(torch::kFloat32).contiguous().clone();  // (same shape)
  c->SumInPlace(buf.data_ptr<float>(), static_cast<size_t>(buf.numel()));
  return buf;
}

double RowMean(Collective* c, double local_mean, int64_t rows) {
  if (!Parallel(c)) return local_mean;
  double buf[2] = {local_mean * static_cast<double>(rows), static_cast<double>(rows)};
  c->SumInPlace(buf, 2);
  return buf[0] / buf[1];
}

torch::Tensor RowMean(Collective* c, const torch::Tensor& local_mean, int64_t rows) {
  if (!Parallel(c)) return local_mean;
  const double total = Sum(c, static_cast<double>(rows));
  return Sum(c, local_mean * static_cast<double>(rows)) / total;
}

void BroadcastParameters(Collective* c, const std::vector<torch::Tensor>& params) {
  if (!Parallel(c)) return;
  torch::NoGradGuard no_grad;
  torch::Tensor flat = nn::FlatParameters(params).to(torch::kFloat32).contiguous();  // (P)
  c->Broadcast(flat.data_ptr<float>(), static_cast<size_t>(flat.numel()), 0);
  nn::SetFlatParameters(params, flat);
}

double ParameterDivergence(Collective* c, const std::vector<torch::Tensor>& params) {
  if (!Parallel(c)) return 0.0;
  torch::NoGradGuard no_grad;
  const torch::Tensor mine = nn::FlatParameters(params).to(torch::kFloat32).contiguous();  // (P)
  torch::Tensor root = mine.clone();
  c->Broadcast(root.data_ptr<float>(), static_cast<size_t>(root.numel()), 0);
  return Sum(c, (mine - root).abs().max().item<double>());  // each term >= 0: zero iff all are identical
}

}  // namespace vild::rl
