#include "vild/il/vild_run.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "vild/core/files.h"
#include "vild/core/stats.h"
#include "vild/core/text.h"

namespace vild::il {

QualityReport MakeQualityReport(const Vild& vild, const data::Dataset& demos, int64_t steps) {
  return MakeQualityReport(vild.Quality(), demos, steps);
}

QualityReport MakeQualityReport(std::vector<DemonstratorQuality> quality, const data::Dataset& demos, int64_t steps) {
  QualityReport r;
  r.steps = steps;
  r.quality = std::move(quality);
  std::vector<double> c, noise, ret;
  bool all_noise = true, all_return = true;
  for (const auto& q : r.quality) {
    c.push_back(q.c_mean);
    const auto& info = demos.demonstrators[static_cast<size_t>(q.k)];
    all_noise = all_noise && info.noise_level.has_value();
    all_return = all_return && info.true_mean_return.has_value();
    noise.push_back(info.noise_level.value_or(NAN));
    ret.push_back(info.true_mean_return.value_or(NAN));
  }
  if (all_noise) r.spearman_noise = SpearmanCorrelation(c, noise);
  if (all_return) r.spearman_return = SpearmanCorrelation(c, ret);
  return r;
}

std::string FormatQualityTable(const QualityReport& report, const data::Dataset& demos) {
  std::vector<const DemonstratorQuality*> ranked;
  for (const auto& q : report.quality) ranked.push_back(&q);
  std::sort(ranked.begin(), ranked.end(), [](auto* a, auto* b) { return a->rank < b->rank; });
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof(line), "%4s %4s  %-20s %10s %12s %10s %13s\n", "rank", "k", "name", "true noise",
                "true return", "c_k (mean)", "reward share");
  out << line;
  for (const auto* q : ranked) {
    const auto& info = demos.demonstrators[static_cast<size_t>(q->k)];
    char noise[32] = "-", ret[32] = "-";
    if (info.noise_level) std::snprintf(noise, sizeof(noise), "%.3f", *info.noise_level);
    if (info.true_mean_return) std::snprintf(ret, sizeof(ret), "%.1f", *info.true_mean_return);
    char c[32] = "not finite";
    if (std::isfinite(q->c_mean)) std::snprintf(c, sizeof(c), "%.4f", q->c_mean);
    std::snprintf(line, sizeof(line), "%4d %4lld  %-20s %10s %12s %10s %12.1f%%\n", q->rank,
                  static_cast<long long>(q->k), PrintableName(info.name).substr(0, 20).c_str(), noise, ret, c,
                  100.0 * q->reward_share);
    out << line;
  }
  const bool finite = std::all_of(report.quality.begin(), report.quality.end(),
                                  [](const DemonstratorQuality& q) { return std::isfinite(q.c_mean); });
  if (!finite) out << "Spearman correlations: none (some c_k are not finite)\n";
  if (!std::isnan(report.spearman_noise)) {
    std::snprintf(line, sizeof(line), "Spearman(c_k, true noise level) = %.3f\n", report.spearman_noise);
    out << line;
  }
  if (!std::isnan(report.spearman_return)) {
    std::snprintf(line, sizeof(line), "Spearman(c_k, true return) = %.3f\n", report.spearman_return);
    out << line;
  }
  return out.str();
}

std::string QualityJson(const QualityReport& report, const data::Dataset& demos) {
  nlohmann::json j;
  j["total_timesteps"] = report.steps;
  j["spearman_noise"] = std::isnan(report.spearman_noise) ? nlohmann::json() : nlohmann::json(report.spearman_noise);
  j["spearman_return"] =
      std::isnan(report.spearman_return) ? nlohmann::json() : nlohmann::json(report.spearman_return);
  j["demonstrators"] = nlohmann::json::array();
  for (const auto& q : report.quality) {
    const auto& info = demos.demonstrators[static_cast<size_t>(q.k)];
    j["demonstrators"].push_back({{"k", q.k},
                                  {"name", info.name},
                                  {"noise_type", info.noise_type},
                                  {"noise_level", info.noise_level ? nlohmann::json(*info.noise_level) : nlohmann::json()},
                                  {"true_mean_return", info.true_mean_return ? nlohmann::json(*info.true_mean_return)
                                                                             : nlohmann::json()},
                                  {"c", q.c},
                                  {"c_mean", q.c_mean},
                                  {"rank", q.rank},
                                  {"reward_share", q.reward_share}});
  }
  return j.dump(2) + "\n";
}

VildLearner::VildLearner(std::unique_ptr<Vild> vild, const data::Dataset& demos, std::string out_dir)
    : vild_(std::move(vild)), demos_(demos), log_(std::move(out_dir), demos) {
  logged_k_ = std::min<int64_t>(20, vild_->demos().num_demonstrators());
}

void VildLearner::Update(const rl::Experience& batch, const rl::LearnerContext& context) {
  const auto t0 = std::chrono::steady_clock::now();
  // On-policy: disc.updates calls, each with the whole batch as agent data; SAC: one per replay batch.
  const int calls = batch.replay ? 1 : vild_->config().disc.updates;
  for (int i = 0; i < calls; ++i) {
    last_ = vild_->DiscriminatorCall(batch.obs, batch.actions, context.env_steps, context.entropy_coef);
  }
  disc_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

torch::Tensor VildLearner::Reward(const rl::Experience& batch) {
  torch::Tensor rewards = vild_->Reward(batch.obs, batch.actions);  // (B) after the updates, as the reference code
  rl_reward_min_ = rewards.min().item<double>();
  rl_reward_max_ = rewards.max().item<double>();
  return rewards;
}

std::vector<std::string> VildLearner::MetricKeys() const {
  std::vector<std::string> keys = {"vild/posterior_loss", "vild/posterior_std", "vild/noise_loss", "vild/reward_loss",
                                   "vild/gradient_penalty", "vild/demo_reward", "vild/agent_reward",
                                   "vild/rl_reward_min",   "vild/rl_reward_max",  "vild/is_weight_mean",
                                   "vild/q_steps"};
  for (int64_t k = 0; k < logged_k_; ++k) keys.push_back("vild/c_" + std::to_string(k));
  return keys;
}

rl::Metrics VildLearner::LastMetrics() const {
  if (last_.calls == 0) return {};
  rl::Metrics m = {{"vild/posterior_loss", last_.posterior_loss}, {"vild/posterior_std", last_.posterior_std},
                   {"vild/noise_loss", last_.noise_loss},
                   {"vild/reward_loss", last_.reward_loss},       {"vild/gradient_penalty", last_.gradient_penalty},
                   {"vild/demo_reward", last_.demo_reward},       {"vild/agent_reward", last_.agent_reward},
                   {"vild/rl_reward_min", rl_reward_min_},        {"vild/rl_reward_max", rl_reward_max_},
                   {"vild/is_weight_mean", last_.is_weight_mean}, {"vild/q_steps", double(last_.q_steps)}};
  const auto q = vild_->Quality();
  for (int64_t k = 0; k < logged_k_; ++k) m.emplace_back("vild/c_" + std::to_string(k), q[static_cast<size_t>(k)].c_mean);
  return m;
}

void VildLearner::OnEvaluate(int64_t steps) {
  report_ = MakeQualityReport(*vild_, demos_, steps);
  log_.Write(report_);
  if (report_cb_) report_cb_(report_);
}

void VildLearner::OnResume(int64_t steps) { log_.OnResume(steps); }

void QualityLog::Write(const QualityReport& report) {
  const int64_t steps = report.steps;
  if (!out_dir_.empty()) {
    WriteTextAtomically(out_dir_ + "/demonstrator_quality.json", QualityJson(report, demos_));
    const std::string csv = out_dir_ + "/demonstrator_quality.csv";
    const bool fresh = !std::filesystem::exists(csv);
    std::ofstream out(csv, std::ios::app);
    if (fresh) {
      for (size_t i = 0; i < csv_keys_.size(); ++i) out << (i ? "," : "") << csv_keys_[i];
      out << "\n";
    }
    for (const auto& q : report.quality) {
      std::ostringstream c_mean, share;
      c_mean << q.c_mean;
      share << q.reward_share;
      const std::map<std::string, std::string> row = {
          {"total_timesteps", std::to_string(steps)},       {"k", std::to_string(q.k)},
          {"name", demos_.demonstrators[static_cast<size_t>(q.k)].name}, {"c_mean", c_mean.str()},
          {"rank", std::to_string(q.rank)},                 {"reward_share", share.str()}};
      for (size_t i = 0; i < csv_keys_.size(); ++i) {
        const auto it = row.find(csv_keys_[i]);
        out << (i ? "," : "") << (it == row.end() ? "" : it->second);  // a column only an older binary wrote
      }
      out << "\n";
    }
  }
}

void QualityLog::OnResume(int64_t steps) {
  if (out_dir_.empty()) return;
  const std::string csv = out_dir_ + "/demonstrator_quality.csv";
  rl::TruncateCsvAfter(csv, steps, 1);
  csv_keys_ = rl::AlignCsvColumns(csv, csv_keys_);  // a run started by a binary that wrote other columns
}

void VildLearner::Save(torch::serialize::OutputArchive& archive) const {
  torch::serialize::OutputArchive v;
  vild_->Save(v);
  archive.write("vild", v);
}

void VildLearner::Load(torch::serialize::InputArchive& archive) {
  torch::serialize::InputArchive v;
  archive.read("vild", v);
  vild_->Load(v);
}

}  // namespace vild::il
