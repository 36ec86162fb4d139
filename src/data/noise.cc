#include "vild/data/noise.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vild::data {

NoiseType ParseNoiseType(const std::string& name) {
  if (name == "gaussian") return NoiseType::kGaussian;
  if (name == "tsd") return NoiseType::kTsd;
  if (name == "pd-gain") return NoiseType::kPdGain;
  throw std::invalid_argument("unknown noise type '" + name + "' (known: gaussian, tsd, pd-gain)");
}

std::string NoiseTypeName(NoiseType type) {
  switch (type) {
    case NoiseType::kGaussian: return "gaussian";
    case NoiseType::kTsd: return "tsd";
    case NoiseType::kPdGain: return "pd-gain";
  }
  return "?";
}

OuProcess::OuProcess(int64_t dim, double sigma0, double sigma_end, int64_t ramp_steps, double theta)
    : dim_(dim), sigma0_(sigma0), sigma_end_(sigma_end), theta_(theta), ramp_steps_(ramp_steps) {
  if (dim <= 0 || ramp_steps <= 0 || !(sigma0 >= 0.0)) {
    throw std::invalid_argument("OuProcess: needs dim > 0, ramp_steps > 0, sigma0 >= 0");
  }
  Reset();
}

void OuProcess::Reset() {
  x_.assign(static_cast<size_t>(dim_), 0.0);
  sigma_ = sigma0_;
  t_ = 0;
}

const std::vector<double>& OuProcess::Sample(Rng& rng) {
  for (auto& x : x_) x += theta_ * (0.0 - x) + sigma_ * rng.Normal();
  const double frac = std::min(1.0, static_cast<double>(t_) / static_cast<double>(ramp_steps_));
  sigma_ = sigma0_ + (sigma_end_ - sigma0_) * frac;
  ++t_;
  return x_;
}

void GaussianActionNoise::Apply(const double* a, double* u, Rng& rng) {
  for (int64_t i = 0; i < act_dim_; ++i) u[i] = a[i] + sigma_ * rng.Normal();
}

TsdActionNoise::TsdActionNoise(int64_t act_dim, double sigma)
    : act_dim_(act_dim), process_(act_dim, sigma, 2.0 * sigma - 0.01, 1000) {}

void TsdActionNoise::Apply(const double* a, double* u, Rng& rng) {
  double l1 = 0.0;
  for (int64_t i = 0; i < act_dim_; ++i) l1 += std::abs(a[i]);
  const double scale = l1 / static_cast<double>(act_dim_);
  const auto& x = process_.Sample(rng);
  for (int64_t i = 0; i < act_dim_; ++i) u[i] = a[i] + x[static_cast<size_t>(i)] * scale;
}

PdGainNoise::PdGainNoise(double sigma) : n1_(1, sigma, 0.001, 500), n2_(1, sigma, 0.001, 500) {}

void PdGainNoise::Reset() {
  n1_.Reset();
  n2_.Reset();
}

PdGainNoise::Gains PdGainNoise::Sample(Rng& rng) {
  Gains g;
  g.angle_p = std::max(0.0, 0.5 - std::abs(n1_.Sample(rng)[0]));
  g.angle_d = std::max(0.0, 1.0 - std::abs(n2_.Sample(rng)[0]));
  return g;
}

}  // namespace vild::data
