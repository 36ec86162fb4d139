#pragma once
// Env wrappers, as gym's: each is an Env around another and forwards seeding, state and the time limit.
//  - RescaleAction: the agent acts in [-1, 1]^d, the inner env sees a * |high| (the reference's
//    NormalizeGymWrapper).
//  - ActionNoise: executes a + stddev N(0, I) (VILD's execution noise Sigma^{1/2}); the agent keeps its a.
//  - EpisodeContext: draws a context c ~ U{0..K-1} at every reset and appends its one-hot to the observation
//    (InfoGAIL's latent code); a fixed context can be set for evaluation.

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "vild/env/env.h"

namespace vild {

class EnvWrapper : public Env {
 public:
  // `inner` is taken by rvalue reference so that a derived class may read inner->spec() in the same call.
  EnvWrapper(std::unique_ptr<Env>&& inner, EnvSpec spec);
  Env& inner() { return *inner_; }
  const Env& inner() const { return *inner_; }

 protected:
  void SeedImpl(uint64_t seed) override;
  void ResetImpl(Rng& rng, double* obs) override;
  StepResult StepImpl(const double* action, double* obs) override;
  // The inner env's whole state, then the wrapper's own words (ExtraState), in one vector.
  std::vector<double> GetPhysicsState() const override;
  void SetPhysicsState(const std::vector<double>& physics) override;
  virtual std::vector<double> ExtraState() const { return {}; }
  virtual void SetExtraState(const std::vector<double>& extra) { (void)extra; }

  std::unique_ptr<Env> inner_;
};

class RescaleAction final : public EnvWrapper {
 public:
  explicit RescaleAction(std::unique_ptr<Env> inner);

 protected:
  StepResult StepImpl(const double* action, double* obs) override;

 private:
  std::vector<double> scaled_;
};

class ActionNoise final : public EnvWrapper {
 public:
  // The noise stream is seeded with SeedFor(seed, 0xE7) whenever the env is seeded with `seed`.
  ActionNoise(std::unique_ptr<Env> inner, double stddev);
  double stddev() const { return stddev_; }

 protected:
  void SeedImpl(uint64_t seed) override;
  StepResult StepImpl(const double* action, double* obs) override;
  std::vector<double> ExtraState() const override;
  void SetExtraState(const std::vector<double>& extra) override;

 private:
  double stddev_;
  Rng noise_;
  std::vector<double> noisy_;
};

class EpisodeContext final : public EnvWrapper {
 public:
  // The context stream is seeded with SeedFor(seed, 0xC7) whenever the env is seeded with `seed`.
  EpisodeContext(std::unique_ptr<Env> inner, int num_contexts);
  int num_contexts() const { return k_; }
  int context() const { return context_; }  // the current episode's
  // From the next reset on, every episode gets context c (evaluation per context); nullopt: random again.
  void set_fixed_context(std::optional<int> c);

 protected:
  void SeedImpl(uint64_t seed) override;
  void ResetImpl(Rng& rng, double* obs) override;
  StepResult StepImpl(const double* action, double* obs) override;
  std::vector<double> ExtraState() const override;
  void SetExtraState(const std::vector<double>& extra) override;

 private:
  void WriteContext(double* obs) const;
  int k_;
  int context_ = 0;
  std::optional<int> fixed_;
  Rng draw_;
};

// The inner-most env's wrapper of type W inside `env`, or nullptr.
template <typename W>
W* FindWrapper(Env& env) {
  for (Env* e = &env;;) {
    if (auto* w = dynamic_cast<W*>(e)) return w;
    auto* wrapper = dynamic_cast<EnvWrapper*>(e);
    if (wrapper == nullptr) return nullptr;
    e = &wrapper->inner();
  }
}

}  // namespace vild
