#pragma once
// The paper's diverse-quality demonstrations (vild_method.md §2.8): one expert rolled out as K demonstrators,
// demonstrator k executing the expert's action corrupted by noise level sigma_k.

#include <cstdint>
#include <string>
#include <vector>

#include "vild/data/dataset.h"
#include "vild/data/noise.h"
#include "vild/env/env.h"

namespace vild::data {

// An expert acting in its own [-1, 1] units (the env sees the action times the action bound).
class Expert {
 public:
  virtual ~Expert() = default;
  virtual void Seed(uint64_t seed) = 0;                      // its sampling noise, reseeded per demonstrator
  virtual void Act(const double* obs, double* unit_action) = 0;  // (act_dim): a sample unless deterministic
  virtual std::string name() const = 0;
};

// gym's PD heuristic for LunarLanderContinuous-v2 (deterministic).
class LunarLanderHeuristicExpert final : public Expert {
 public:
  void Seed(uint64_t) override {}
  void Act(const double* obs, double* unit_action) override;
  std::string name() const override { return "lunar-lander-heuristic"; }
};

struct GeneratorConfig {
  std::string noise = "gaussian";  // gaussian | tsd | pd-gain (LunarLander heuristic only)
  std::vector<double> levels = {0.01, 0.05, 0.1, 0.25, 0.4, 0.6, 0.7, 0.8, 0.9, 1.0};  // sigma_k
  int64_t min_pairs = 1000;   // per demonstrator; the episode that reaches it runs to its end
  uint64_t seed = 1;          // env, expert and noise are reseeded with it before every level (the reference)
  std::string source;         // recorded in the metadata, e.g. the command line
  void Validate() const;      // throws std::invalid_argument naming the field and value
};

// What one demonstrator's rollouts gave (the paper's Table 1/2 row).
struct GeneratedDemonstrator {
  double level = 0.0;
  int64_t pairs = 0;
  int64_t episodes = 0;
  double mean_return = 0.0;
  double std_return = 0.0;
};

// Rolls out `expert` on `env` once per level. The env receives clip(u, -1, 1) x bound; the dataset stores the
// unclipped u and the state it was taken in (not the reference's (s_{t+1}, a_t) pairing).
Dataset GenerateDemonstrations(const GeneratorConfig& config, Expert& expert, Env& env,
                               std::vector<GeneratedDemonstrator>* summary = nullptr);

// Version string stored in generated datasets.
constexpr const char* kGeneratorVersion = "vild-generate 1";

}  // namespace vild::data
