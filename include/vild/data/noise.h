#pragma once
// The paper's noisy-demonstrator models (vild_method.md §2.8): Gaussian action noise, the time-and-action-
// dependent "TSD" noise (a reversed Ornstein-Uhlenbeck process scaled by the action), and the OU process
// that perturbs the LunarLander heuristic's PD gains.

#include <cstdint>
#include <string>
#include <vector>

#include "vild/core/rng.h"

namespace vild::data {

enum class NoiseType { kGaussian, kTsd, kPdGain };
NoiseType ParseNoiseType(const std::string& name);  // "gaussian" | "tsd" | "pd-gain"; throws naming it
std::string NoiseTypeName(NoiseType type);

// x <- x + theta (0 - x) + sigma eps (no dt), then sigma <- sigma0 + (sigma_end - sigma0) min(1, t / ramp_steps):
// evolve first, then update sigma with the step counter t (so steps 0 and 1 both use sigma0), as the
// reference generator's `TN` class.
class OuProcess {
 public:
  OuProcess(int64_t dim, double sigma0, double sigma_end, int64_t ramp_steps, double theta = 0.15);
  void Reset();                                  // a new episode: x = 0, sigma = sigma0, t = 0
  const std::vector<double>& Sample(Rng& rng);   // (dim) the evolved state
  double sigma() const { return sigma_; }        // the sigma the next Sample uses

 private:
  int64_t dim_;
  double sigma0_, sigma_end_, theta_;
  int64_t ramp_steps_;
  double sigma_;
  int64_t t_ = 0;
  std::vector<double> x_;
};

// Additive action noise u = a + n (Gaussian or TSD), reset at every episode start.
class ActionNoise {
 public:
  virtual ~ActionNoise() = default;
  virtual void Reset() = 0;
  virtual void Apply(const double* a, double* u, Rng& rng) = 0;  // a, u: (act_dim)
};

// u = a + N(0, sigma^2 I).
class GaussianActionNoise final : public ActionNoise {
 public:
  GaussianActionNoise(int64_t act_dim, double sigma) : act_dim_(act_dim), sigma_(sigma) {}
  void Reset() override {}
  void Apply(const double* a, double* u, Rng& rng) override;

 private:
  int64_t act_dim_;
  double sigma_;
};

// u = a + x_t (||a||_1 / d_a), x_t the OU process whose sigma grows from sigma_k to 2 sigma_k - 0.01 over
// 1000 steps ("reversed" decay).
class TsdActionNoise final : public ActionNoise {
 public:
  TsdActionNoise(int64_t act_dim, double sigma);
  void Reset() override { process_.Reset(); }
  void Apply(const double* a, double* u, Rng& rng) override;

 private:
  int64_t act_dim_;
  OuProcess process_;
};

// The LunarLander demonstrators' gain noise: two independent scalar OU processes with sigma decaying
// from sigma_k to 0.001 over 500 steps; P = max(0, 0.5 - |n1|), D = max(0, 1 - |n2|) of the angle controller.
class PdGainNoise {
 public:
  explicit PdGainNoise(double sigma);
  void Reset();
  struct Gains {
    double angle_p = 0.5;
    double angle_d = 1.0;
  };
  Gains Sample(Rng& rng);

 private:
  OuProcess n1_, n2_;
};

}  // namespace vild::data
