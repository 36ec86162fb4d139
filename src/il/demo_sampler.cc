#include "vild/il/demo_sampler.h"

#include <algorithm>
#include <numeric>

namespace vild::il {

DemoTensors ToTensors(const data::Dataset& dataset) {
  dataset.Validate(dataset.meta.source.empty() ? "demonstrations" : dataset.meta.source);
  const int64_t n = dataset.size();
  DemoTensors t;
  t.obs = torch::from_blob(const_cast<float*>(dataset.observations.data()), {n, dataset.meta.obs_dim},
                           torch::kFloat32)
              .clone();  // (N, ds)
  t.actions = torch::from_blob(const_cast<float*>(dataset.actions.data()), {n, dataset.meta.act_dim},
                               torch::kFloat32)
                  .clone();  // (N, da)
  t.k = torch::from_blob(const_cast<int32_t*>(dataset.demonstrator.data()), {n}, torch::kInt32)
            .to(torch::kInt64);  // (N)
  t.ranges = dataset.DemonstratorRanges();
  return t;
}

DemoSampler::DemoSampler(DemoTensors demos, int64_t batch_size, nn::Sharding sharding, at::Generator gen,
                         uint64_t is_seed)
    : demos_(std::move(demos)), batch_size_(batch_size), sharding_(sharding), gen_(std::move(gen)), rng_(is_seed) {}

torch::Tensor DemoSampler::UniformIndex() {
  const int64_t n = demos_.size();
  return torch::randperm(n, gen_, torch::kLong).slice(0, 0, std::min(n, batch_size_));  // (B)
}

DemoRows DemoSampler::Gather(const torch::Tensor& index) const {
  const int64_t b = index.size(0);
  DemoRows rows{torch::empty({b, demos_.obs.size(1)}, demos_.obs.options()),
                torch::empty({b, demos_.actions.size(1)}, demos_.actions.options()),
                demos_.k.index_select(0, index)};
  nn::RunShards(sharding_, [&](int s) {  // copies of random rows: the halves on the update threads
    torch::NoGradGuard no_grad;
    const auto [lo, hi] = nn::ShardRows(b, s, sharding_.shards);
    const torch::Tensor part = index.slice(0, lo, hi);
    torch::Tensor obs = rows.obs.slice(0, lo, hi), u = rows.u.slice(0, lo, hi);  // views written in place
    torch::index_select_out(obs, demos_.obs, 0, part);
    torch::index_select_out(u, demos_.actions, 0, part);
  });
  return rows;
}

IsBatch DemoSampler::ImportanceSample(const std::vector<double>& proposal, IsWeights weights, bool reference_draw) {
  IsBatch out;
  out.proposal = proposal;
  const auto num_k = static_cast<int64_t>(proposal.size());
  std::vector<double> cdf(out.proposal.size());
  std::partial_sum(out.proposal.begin(), out.proposal.end(), cdf.begin());
  const bool reference = reference_draw;
  std::vector<std::vector<int64_t>> pools(static_cast<size_t>(num_k));  // this call's copies, filled on first use
  std::vector<bool> filled(static_cast<size_t>(num_k), false);
  const int64_t b = batch_size_;
  std::vector<int64_t> index(static_cast<size_t>(b));
  std::vector<float> weight(static_cast<size_t>(b));
  const double kk = static_cast<double>(num_k);
  for (int64_t slot = 0; slot < b; ++slot) {
    const double x = rng_.Uniform() * cdf.back();
    const auto k = static_cast<size_t>(
        std::min<int64_t>(std::upper_bound(cdf.begin(), cdf.end(), x) - cdf.begin(), num_k - 1));
    std::vector<int64_t>& pool = pools[k];
    if (!filled[k] || pool.empty()) {  // an exhausted pool starts over (only with >= B draws from one block)
      const data::IndexRange& r = demos_.ranges[k];
      pool.resize(static_cast<size_t>(r.size()));
      std::iota(pool.begin(), pool.end(), r.begin);
      filled[k] = true;
    }
    const auto i = static_cast<int64_t>(rng_.UniformInt(static_cast<uint64_t>(pool.size())));
    // The reference returns position + first remaining element, not the element at that position: in effect
    // a draw with replacement from a window that shrinks at its top end (vild_method.md §1.8 step 2, §4.7).
    index[static_cast<size_t>(slot)] = reference ? i + pool.front() : pool[static_cast<size_t>(i)];
    pool.erase(pool.begin() + i);
    const double w = 1.0 / (kk * out.proposal[k]);
    weight[static_cast<size_t>(slot)] = static_cast<float>(
        weights == IsWeights::kTruncated ? std::min(1.0, w) : weights == IsWeights::kUntruncated ? w : 1.0);
  }
  out.index = torch::tensor(index, torch::kLong);    // (B)
  out.weight = torch::tensor(weight, torch::kFloat32);  // (B)
  return out;
}

}  // namespace vild::il
