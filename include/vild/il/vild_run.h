#pragma once
// VILD as a reward learner (rl/reward_learner.h): the discriminator calls on each agent batch (on-policy:
// disc.updates calls on the whole batch; SAC: one call on each replay mini-batch), then r_phi as the reward; at
// every evaluation the demonstrators' estimated quality is ranked and written to the run directory.

#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vild/core/stats.h"
#include "vild/data/dataset.h"
#include "vild/il/vild.h"
#include "vild/rl/agent.h"
#include "vild/rl/reward_learner.h"
#include "vild/rl/trainer.h"

namespace vild::il {

struct QualityReport {
  int64_t steps = 0;
  std::vector<DemonstratorQuality> quality;  // (K), in k order
  double spearman_noise = NAN;   // corr(c_mean, true noise level) when every level is known (1 = exact ranking)
  double spearman_return = NAN;  // corr(c_mean, true mean return) when known (-1 = exact ranking)
};
QualityReport MakeQualityReport(std::vector<DemonstratorQuality> quality, const data::Dataset& demos, int64_t steps);
QualityReport MakeQualityReport(const Vild& vild, const data::Dataset& demos, int64_t steps);
// A table ranked best first: rank, k, name, true noise, true return, c_mean.
std::string FormatQualityTable(const QualityReport& report, const data::Dataset& demos);
std::string QualityJson(const QualityReport& report, const data::Dataset& demos);  // the JSON written each eval

// A method that estimates each demonstrator's quality (VILD, BC-D): the CLI prints and writes its ranking.
class DemonstratorRanking {
 public:
  virtual ~DemonstratorRanking() = default;
  virtual std::vector<DemonstratorQuality> Quality() const = 0;
};

// The ranking files of a run directory: demonstrator_quality.json (the latest) and demonstrator_quality.csv (one row
// per demonstrator per evaluation); nothing when `out_dir` is empty.
class QualityLog {
 public:
  QualityLog(std::string out_dir, const data::Dataset& demos) : out_dir_(std::move(out_dir)), demos_(demos) {}
  void Write(const QualityReport& report);
  // After a resume from the checkpoint at `steps`: drops later rows, keeps the columns an older binary wrote.
  void OnResume(int64_t steps);

 private:
  std::string out_dir_;
  const data::Dataset& demos_;
  std::vector<std::string> csv_keys_ = {"total_timesteps", "k", "name", "c_mean", "rank", "reward_share"};
};

class VildLearner final : public rl::RewardLearner, public DemonstratorRanking {
 public:
  // Writes the ranking into `out_dir` when not empty. `demos` must outlive the learner.
  VildLearner(std::unique_ptr<Vild> vild, const data::Dataset& demos, std::string out_dir);

  const std::string& name() const override { return name_; }
  double Pretrain() override { return vild_->PretrainPosterior(); }
  double execution_noise() const override { return vild_->config().execution_noise; }
  void Update(const rl::Experience& batch, const rl::LearnerContext& context) override;
  torch::Tensor Reward(const rl::Experience& batch) override;
  std::vector<std::string> MetricKeys() const override;
  rl::Metrics LastMetrics() const override;
  void OnEvaluate(int64_t steps) override;
  void OnResume(int64_t steps) override;
  void Save(torch::serialize::OutputArchive& archive) const override;
  void Load(torch::serialize::InputArchive& archive) override;

  std::vector<DemonstratorQuality> Quality() const override { return vild_->Quality(); }
  Vild& vild() { return *vild_; }
  const Vild& vild() const { return *vild_; }
  void set_report_callback(std::function<void(const QualityReport&)> cb) { report_cb_ = std::move(cb); }
  const QualityReport& last_report() const { return report_; }
  double discriminator_seconds() const { return disc_seconds_; }  // wall time in discriminator calls

 private:
  std::string name_ = "vild";
  std::unique_ptr<Vild> vild_;
  const data::Dataset& demos_;
  QualityLog log_;
  VildMetrics last_;
  double rl_reward_min_ = 0.0;  // range of the reward handed to RL on the last batch (the reference log's [D] min/max)
  double rl_reward_max_ = 0.0;
  double disc_seconds_ = 0.0;
  int64_t logged_k_ = 0;  // per-k c columns in progress.csv (at most 20)
  QualityReport report_;
  std::function<void(const QualityReport&)> report_cb_;
};

}  // namespace vild::il
