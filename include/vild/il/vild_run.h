#pragma once
// Wires VILD into an RL agent and the trainer: the reward hook runs the discriminator calls on each agent batch
// (on-policy: reward_updates calls on the whole batch; SAC: one call on each replay mini-batch) and returns
// r_phi; at every evaluation the demonstrators' estimated quality is ranked and written to the run directory.

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vild/core/stats.h"
#include "vild/data/dataset.h"
#include "vild/il/vild.h"
#include "vild/rl/agent.h"
#include "vild/rl/trainer.h"

namespace vild::il {

struct QualityReport {
  int64_t steps = 0;
  std::vector<DemonstratorQuality> quality;  // (K), in k order
  double spearman_noise = NAN;   // corr(c_mean, true noise level) when every level is known (1 = exact ranking)
  double spearman_return = NAN;  // corr(c_mean, true mean return) when known (-1 = exact ranking)
};
QualityReport MakeQualityReport(const Vild& vild, const data::Dataset& demos, int64_t steps);
// A table ranked best first: rank, k, name, true noise, true return, c_mean.
std::string FormatQualityTable(const QualityReport& report, const data::Dataset& demos);
std::string QualityJson(const QualityReport& report, const data::Dataset& demos);  // the JSON written each eval

class VildHooks final : public rl::TrainerHooks {
 public:
  // Installs the reward hook and the execution noise on `agent`; writes into `out_dir` when not empty.
  VildHooks(Vild& vild, rl::Agent& agent, const data::Dataset& demos, std::string out_dir);

  void BeforeIterate(int64_t steps) override { steps_ = steps; }
  rl::Metrics AfterIterate() override;
  std::vector<std::string> MetricKeys() const override;
  void OnEvaluate(int64_t steps) override;
  void Save(torch::serialize::OutputArchive& archive) const override;
  void Load(torch::serialize::InputArchive& archive) override;
  void OnResume(int64_t steps) override;

  void set_report_callback(std::function<void(const QualityReport&)> cb) { report_cb_ = std::move(cb); }
  const QualityReport& last_report() const { return report_; }
  double discriminator_seconds() const { return disc_seconds_; }  // wall time in discriminator calls

 private:
  Vild& vild_;
  rl::Agent& agent_;
  const data::Dataset& demos_;
  std::string out_dir_;
  int64_t steps_ = 0;
  VildMetrics last_;
  double rl_reward_min_ = 0.0;  // range of the reward handed to RL on the last batch (the reference log's [D] min/max)
  double rl_reward_max_ = 0.0;
  bool updated_ = false;
  double disc_seconds_ = 0.0;
  int64_t logged_k_ = 0;  // per-k c columns in progress.csv (at most 20)
  std::vector<std::string> csv_keys_ = {"total_timesteps", "k", "name", "c_mean", "rank", "reward_share"};
  QualityReport report_;
  std::function<void(const QualityReport&)> report_cb_;
};

}  // namespace vild::il
