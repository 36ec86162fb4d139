// Reductions across data-parallel workers (vild/rl/collective.h).
#include "vild/rl/collective.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "vild/nn/policies.h"

namespace vild::rl {

namespace {
bool Parallel(Collective* c) { return c != nullptr && c->size() > 1; }

// Every worker's `count`, summed: the total over the workers, and in `start` the sum over the ranks before this one
// (where this worker's items go in a concatenation in rank order).
int64_t RankOffset(Collective* c, int64_t count, int64_t* start) {
  std::vector<double> counts(static_cast<size_t>(c->size()), 0.0);
  counts[static_cast<size_t>(c->rank())] = static_cast<double>(count);
  c->SumInPlace(counts.data(), counts.size());
  int64_t total = 0;
  for (int r = 0; r < c->size(); ++r) {
    if (r == c->rank()) *start = total;
    total += static_cast<int64_t>(counts[static_cast<size_t>(r)]);
  }
  return total;
}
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

void MeanGradients(Collective* c, const std::vector<torch::Tensor>& params, int64_t rows) {
  if (!Parallel(c)) return;
  int64_t n = 0;
  for (const torch::Tensor& p : params) n += p.numel();
  torch::Tensor buf = torch::zeros({n + 1}, torch::kFloat32);  // (P + 1): rows x gradient, then rows
  int64_t at = 0;
  for (const torch::Tensor& p : params) {
    if (p.grad().defined()) buf.slice(0, at, at + p.numel()).copy_(p.grad().reshape({-1}).to(torch::kFloat32) * rows);
    at += p.numel();
  }
  buf[n] = static_cast<float>(rows);
  c->SumInPlace(buf.data_ptr<float>(), static_cast<size_t>(buf.numel()));
  const double total = buf[n].item<double>();
  at = 0;
  for (const torch::Tensor& p : params) {
    torch::Tensor g = torch::empty_like(p);  // its own storage: a view of buf could not be zeroed by the optimizer
    g.copy_(buf.slice(0, at, at + p.numel()).view(p.sizes()) / total);
    const_cast<torch::Tensor&>(p).mutable_grad() = g;
    at += p.numel();
  }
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

std::vector<std::string> Collective::Gather(const std::string& bytes, int root) {
  const int n = size();
  std::vector<double> lengths(static_cast<size_t>(n), 0.0);
  lengths[static_cast<size_t>(rank())] = static_cast<double>(bytes.size());
  SumInPlace(lengths.data(), lengths.size());
  size_t longest = 0;
  for (double l : lengths) longest = std::max(longest, static_cast<size_t>(l));
  std::vector<float> buf(longest * static_cast<size_t>(n), 0.0f);  // rank r's bytes at [r * longest, ...)
  for (size_t i = 0; i < bytes.size(); ++i) {
    buf[static_cast<size_t>(rank()) * longest + i] = static_cast<float>(static_cast<unsigned char>(bytes[i]));
  }
  SumInPlace(buf.data(), buf.size());
  std::vector<std::string> out;
  if (rank() != root) return out;
  for (int r = 0; r < n; ++r) {
    std::string s(static_cast<size_t>(lengths[static_cast<size_t>(r)]), '\0');
    for (size_t i = 0; i < s.size(); ++i) s[i] = static_cast<char>(static_cast<unsigned char>(buf[r * longest + i]));
    out.push_back(std::move(s));
  }
  return out;
}

torch::Tensor AllGatherRows(Collective* c, const torch::Tensor& local, int64_t* offset) {
  if (!Parallel(c)) {
    if (offset != nullptr) *offset = 0;
    return local;
  }
  int64_t start = 0;
  const int64_t total = RankOffset(c, local.size(0), &start);
  std::vector<int64_t> shape = local.sizes().vec();
  shape[0] = total;
  torch::Tensor all = torch::zeros(shape, torch::kFloat32);  // (sum of rows, ...): zeros except this worker's rows
  all.slice(0, start, start + local.size(0)).copy_(local.detach().to(torch::kFloat32));
  c->SumInPlace(all.data_ptr<float>(), static_cast<size_t>(all.numel()));  // x + 0 = x: the rows arrive exact
  if (offset != nullptr) *offset = start;
  return all;
}

std::vector<double> AllGather(Collective* c, const std::vector<double>& local) {
  if (!Parallel(c)) return local;
  int64_t start = 0;
  const int64_t total = RankOffset(c, static_cast<int64_t>(local.size()), &start);
  std::vector<double> all(static_cast<size_t>(total), 0.0);
  std::copy(local.begin(), local.end(), all.begin() + static_cast<std::ptrdiff_t>(start));
  if (total > 0) c->SumInPlace(all.data(), all.size());
  return all;
}

void CheckWorkersAgree(Collective* c, const std::vector<torch::Tensor>& params, const std::string& who, int64_t update) {
  const double divergence = ParameterDivergence(c, params);
  if (divergence != 0.0) {
    throw std::runtime_error(who + ": after update " + std::to_string(update) + " the workers' parameters differ (by " +
                             std::to_string(divergence) + " summed over workers): the data-parallel run stopped");
  }
}

}  // namespace vild::rl
