#include "vild/rl/trainer.h"

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <map>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "vild/core/csv.h"
#include "vild/core/files.h"
#include "vild/env/wrappers.h"

namespace vild::rl {

namespace {

// Metrics as a JSON list of keys plus a float64 tensor of values (exact doubles).
void WriteMetrics(torch::serialize::OutputArchive& archive, const std::string& key, const Metrics& m) {
  nlohmann::json keys = nlohmann::json::array();
  std::vector<double> values;
  for (const auto& kv : m) keys.push_back(kv.first), values.push_back(kv.second);
  archive.write(key + "_keys", c10::IValue(keys.dump()));
  archive.write(key + "_values", torch::tensor(values, torch::kFloat64));
}

// Empty for checkpoints written before these keys existed.
Metrics ReadMetrics(torch::serialize::InputArchive& archive, const std::string& key) {
  c10::IValue keys;
  torch::Tensor values;
  if (!archive.try_read(key + "_keys", keys) || !archive.try_read(key + "_values", values)) return {};
  const nlohmann::json names = nlohmann::json::parse(keys.toStringRef());
  if (static_cast<int64_t>(names.size()) != values.numel()) {
    throw std::invalid_argument("checkpoint entry " + key + " has " + std::to_string(names.size()) + " keys but " +
                                std::to_string(values.numel()) + " values");
  }
  Metrics m;
  for (size_t i = 0; i < names.size(); ++i) m.emplace_back(names[i].get<std::string>(), values.data_ptr<double>()[i]);
  return m;
}

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

double Mean(const std::deque<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

std::string FormatValue(double v) {
  if (std::isnan(v)) return "";
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

void AppendLine(const std::string& path, const std::string& line) {
  std::ofstream out(path, std::ios::app | std::ios::binary);
  if (!out) throw std::runtime_error("cannot append to " + path + ": " + std::strerror(errno));
  out << line << "\n";
  if (!out.flush()) throw std::runtime_error("cannot append to " + path + " (is the disk full?)");
}

// A non-finite loss, policy std or KL means the update diverged (later updates only spread the NaN): the run stops
// before it writes another checkpoint, so the last good one stays on disk.
void CheckFinite(const Metrics& metrics, int64_t step, int64_t last_checkpoint, const std::string& dir) {
  for (const auto& [key, value] : metrics) {
    if (std::isfinite(value)) continue;
    if (key.find("loss") == std::string::npos && key != "train/std" && key != "train/approx_kl") continue;
    std::ostringstream msg;
    msg << "training diverged at step " << step << ": " << key << " is " << value << "; stopped";
    if (!dir.empty() && last_checkpoint >= 0) {
      msg << " (the last good checkpoint, step " << last_checkpoint << ", is " << dir << "/checkpoint.pt)";
    } else if (!dir.empty()) {
      msg << " before its first checkpoint";
    }
    msg << ". Check the demonstrations for extreme values (`vild data info`) or lower the learning rates";
    throw std::runtime_error(msg.str());
  }
}

}  // namespace

bool TruncateCsvAfter(const std::string& path, int64_t steps, int header_lines) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::stringstream whole;
  whole << in.rdbuf();
  in.close();
  const std::string text = whole.str();
  std::string kept;
  int lines = 0;
  bool changed = false;
  for (size_t start = 0; start < text.size();) {
    const size_t nl = text.find('\n', start);
    if (nl == std::string::npos) {  // a line cut short by a kill during its append
      changed = true;
      break;
    }
    const std::string line = text.substr(start, nl - start);
    start = nl + 1;
    if (lines++ < header_lines) {
      kept += line + "\n";
      continue;
    }
    const std::string first = line.substr(0, line.find(','));
    char* end = nullptr;
    const long long at = first.empty() ? 0 : std::strtoll(first.c_str(), &end, 10);
    if (!first.empty() && end == first.c_str() + first.size() && at <= steps) {
      kept += line + "\n";
    } else {
      changed = true;
    }
  }
  if (lines < header_lines) return false;
  if (changed) WriteTextAtomically(path, kept);  // through a temporary: a kill here never loses the rows
  return true;
}

std::vector<std::string> AlignCsvColumns(const std::string& path, std::vector<std::string> keys) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) return keys;
  const std::vector<std::string> old = SplitCsvLine(line);
  if (old == keys) return keys;
  for (const std::string& k : old) {
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  }
  std::vector<size_t> source(keys.size());  // old column of each new one (old.size(): none)
  for (size_t i = 0; i < keys.size(); ++i) {
    source[i] = static_cast<size_t>(std::find(old.begin(), old.end(), keys[i]) - old.begin());
  }
  std::string text;
  for (size_t i = 0; i < keys.size(); ++i) text += (i ? "," : "") + keys[i];
  text += "\n";
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = SplitCsvLine(line);
    for (size_t i = 0; i < keys.size(); ++i) {
      text += (i ? "," : "") + (source[i] < cells.size() ? cells[source[i]] : std::string());
    }
    text += "\n";
  }
  in.close();
  WriteTextAtomically(path, text);
  return keys;
}

void TrainerConfig::Validate() const {
  if (total_steps < 1) throw std::invalid_argument("steps must be >= 1, got " + std::to_string(total_steps));
  if (eval_every < 1) throw std::invalid_argument("eval_every must be >= 1, got " + std::to_string(eval_every));
  if (eval_episodes < 1) throw std::invalid_argument("eval_episodes must be >= 1, got " + std::to_string(eval_episodes));
  if (checkpoint_every < 0) {
    throw std::invalid_argument("checkpoint_every must be >= 0, got " + std::to_string(checkpoint_every));
  }
}

Trainer::Trainer(const TrainerConfig& config, std::unique_ptr<Agent> agent, std::unique_ptr<Env> eval_env,
                 uint64_t seed)
    : config_(config), agent_(std::move(agent)), eval_env_(std::move(eval_env)) {
  config_.Validate();
  eval_env_->Seed(seed);  // seeded like the training env and never reseeded (the reference protocol)
  csv_keys_ = {"time/total_timesteps", "time/iterations", "time/episodes", "time/fps", "time/time_elapsed",
               "rollout/ep_rew_mean", "rollout/ep_len_mean", "eval/mean_reward", "eval/std_error",
               "eval/mean_ep_length"};
  for (const std::string& k : agent_->MetricKeys()) csv_keys_.push_back(k);
  if (auto* context = FindWrapper<EpisodeContext>(*eval_env_)) {
    eval_contexts_ = context->num_contexts();
    for (int c = 0; c < eval_contexts_; ++c) csv_keys_.insert(csv_keys_.begin() + 10 + c, "eval/context_" + std::to_string(c));
  }
}

void Trainer::set_reward_learner(RewardLearner* learner) {
  learner_ = learner;
  if (learner_ != nullptr) {
    for (const std::string& k : learner_->MetricKeys()) csv_keys_.push_back(k);
  }
}

void Trainer::StartEvaluation(const Metrics& train) {
  FinishEvaluation();
  if (learner_ != nullptr) learner_->OnEvaluate(steps_);
  agent_->OnEvaluate(steps_);
  PendingEval p;
  p.steps = steps_;
  p.row = MakeRow(train);
  p.policy = SerializePolicy(*agent_);
  std::shared_ptr<PolicyRunner> runner = PolicyFromBytes(p.policy, eval_env_->spec(), "snapshot");
  auto evaluate = [runner, env = eval_env_.get(), episodes = config_.eval_episodes, k = eval_contexts_] {
    const auto act = [&runner](const double* o, double* a) { runner->ActGreedy(o, a); };
    if (k == 0) return EvaluateGreedy(act, *env, episodes);
    return EvaluatePerContext(act, *env, episodes);
  };
  if (config_.eval_async) {
    p.result = std::async(std::launch::async, evaluate);  // the eval env is touched by nobody else until Finish
  } else {
    std::promise<EvalResult> done;
    done.set_value(evaluate());
    p.result = done.get_future();
  }
  pending_ = std::move(p);
}

void Trainer::FinishEvaluation() {
  if (!pending_) return;
  PendingEval p = std::move(*pending_);
  pending_.reset();
  const EvalResult e = p.result.get();
  if (!std::isfinite(e.mean_return)) {
    throw std::runtime_error("the evaluation at step " + std::to_string(p.steps) + " returned " +
                             std::to_string(e.mean_return) + ": the policy's actions are not finite; stopped");
  }
  last_eval_ = {{"eval/mean_reward", e.mean_return}, {"eval/std_error", e.std_error},
                {"eval/mean_ep_length", e.mean_length}};
  for (size_t c = 0; c < e.context_means.size(); ++c) {
    last_eval_.emplace_back("eval/context_" + std::to_string(c), e.context_means[c]);
  }
  evals_.emplace_back(p.steps, e.mean_return);
  if (e.mean_return > best_eval_) {
    best_eval_ = e.mean_return;
    if (!config_.out_dir.empty()) WriteTextAtomically(config_.out_dir + "/best_model.pt", p.policy);
  }
  for (const auto& kv : last_eval_) p.row[kv.first] = kv.second;
  WriteRow(std::move(p.row));
}

Trainer::Row Trainer::MakeRow(const Metrics& train) const {
  Row row = {{"time/total_timesteps", double(steps_)},
             {"time/iterations", double(iterations_)},
             {"time/episodes", double(episodes_)},
             {"time/fps", elapsed_s_ > 0 ? steps_ / elapsed_s_ : 0.0},
             {"time/time_elapsed", elapsed_s_},
             {"rollout/ep_rew_mean", Mean(recent_returns_)},
             {"rollout/ep_len_mean", Mean(recent_lengths_)}};
  for (const auto& kv : last_eval_) row[kv.first] = kv.second;
  for (const auto& kv : train) row[kv.first] = kv.second;
  return row;
}

void Trainer::WriteRow(Row row) {
  if (!config_.out_dir.empty()) {
    std::string line;
    for (size_t i = 0; i < csv_keys_.size(); ++i) {
      auto it = row.find(csv_keys_[i]);
      line += (i ? "," : "") + (it == row.end() ? std::string() : FormatValue(it->second));
    }
    AppendLine(config_.out_dir + "/progress.csv", line);
  }
  if (tensorboard_) {
    std::vector<std::pair<std::string, double>> scalars;
    for (const std::string& k : csv_keys_) {
      const auto it = row.find(k);
      if (it != row.end() && k != "time/total_timesteps") scalars.emplace_back(k, it->second);
    }
    tensorboard_->Scalars(static_cast<int64_t>(row["time/total_timesteps"]), scalars);
  }
  if (progress_) {
    ProgressInfo p{static_cast<int64_t>(row["time/total_timesteps"]), config_.total_steps, row["time/fps"],
                   row["time/time_elapsed"], evals_.empty() ? 0.0 : evals_.back().second, !evals_.empty()};
    progress_(p);
  }
}

void Trainer::Run(bool resume) {
  const std::string run_dir = config_.out_dir;  // every worker reads the checkpoint; only the writer writes
  const std::string dir = writer() ? run_dir : std::string();
  if (!dir.empty()) fs::create_directories(dir);
  if (resume) {
    if (run_dir.empty()) throw std::invalid_argument("resume needs a run directory");
    LoadCheckpoint(run_dir + "/checkpoint.pt");
    last_checkpoint_ = steps_;
  }
  if (resume && !dir.empty()) {
    // Rows are evaluations; the checkpoint holds those before next_eval_ (one at its own step comes after it).
    // A file without its header (lost to a crash of an older binary) starts again from a header.
    if (!TruncateCsvAfter(dir + "/progress.csv", next_eval_ - 1, 1)) WriteTextAtomically(dir + "/progress.csv", ProgressHeader());
    if (!TruncateCsvAfter(dir + "/monitor.csv", steps_, 2)) WriteTextAtomically(dir + "/monitor.csv", MonitorHeader());
    csv_keys_ = AlignCsvColumns(dir + "/progress.csv", csv_keys_);  // a run started by a binary with other metrics
    if (learner_ != nullptr) learner_->OnResume(steps_);
  }
  if (resume) agent_->OnResume(steps_);
  if (!resume && !run_dir.empty()) {
    if (!dir.empty()) {
      WriteTextAtomically(dir + "/progress.csv", ProgressHeader());
      WriteTextAtomically(dir + "/monitor.csv", MonitorHeader());
    }
    next_eval_ = 0;
    next_checkpoint_ = config_.checkpoint_every;
  }
  if (!dir.empty() && config_.tensorboard) {
    tensorboard_ = std::make_unique<TensorBoardWriter>(dir);
    // TensorBoard drops what earlier files logged after the rows progress.csv keeps (steps < next_eval_).
    if (resume) tensorboard_->SessionStart(next_eval_ - 1);
  }
  const auto start = Clock::now();
  const double elapsed_before = elapsed_s_;
  if (!resume) {
    last_train_.clear();
    last_hooks_.clear();
  }
  const auto with_hooks = [&] {
    Metrics m = last_train_;
    m.insert(m.end(), last_hooks_.begin(), last_hooks_.end());
    return m;
  };
  while (steps_ < config_.total_steps) {
    if (steps_ >= next_eval_) {  // before this step's update, so step 0 evaluates the untrained policy
      elapsed_s_ = elapsed_before + std::chrono::duration<double>(Clock::now() - start).count();
      if (writer()) StartEvaluation(with_hooks());
      while (next_eval_ <= steps_) next_eval_ += config_.eval_every;
    }
    Collected r = agent_->Collect();
    if (parallel()) {  // every worker's steps and finished episodes, in rank order
      r.steps = static_cast<int64_t>(std::llround(Sum(comm_, static_cast<double>(r.steps))));
      r.episode_returns = AllGather(comm_, r.episode_returns);
      const std::vector<double> lengths =
          AllGather(comm_, std::vector<double>(r.episode_lengths.begin(), r.episode_lengths.end()));
      r.episode_lengths.assign(lengths.begin(), lengths.end());
    }
    if (r.experience) {
      if (learner_ != nullptr) {  // the learner trains on the batch (all workers' rows), then rewards it
        const LearnerContext context{steps_ + r.steps, agent_->entropy_coef(), agent_.get()};
        Experience& mine = *r.experience;
        int64_t offset = 0;
        const Experience all = !parallel() ? mine
                                           : Experience{AllGatherRows(comm_, mine.obs, &offset),
                                                        AllGatherRows(comm_, mine.actions),
                                                        AllGatherRows(comm_, mine.next_obs),
                                                        AllGatherRows(comm_, mine.rewards), mine.replay};
        learner_->Update(all, context);
        mine.rewards = learner_->Reward(all).slice(0, offset, offset + mine.size());  // (B) this worker's rows
      }
      Metrics m = agent_->Learn(*r.experience);
      CheckFinite(m, steps_ + r.steps, last_checkpoint_, dir);
      if (!m.empty()) last_train_ = std::move(m);
      if (learner_ != nullptr) {
        last_hooks_ = learner_->LastMetrics();
        CheckFinite(last_hooks_, steps_ + r.steps, last_checkpoint_, dir);
      }
    }
    steps_ += r.steps;
    ++iterations_;
    elapsed_s_ = elapsed_before + std::chrono::duration<double>(Clock::now() - start).count();
    // Log an evaluation as soon as its episodes are done rather than when the next one starts (the same row).
    if (pending_ && pending_->result.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
      FinishEvaluation();
    }
    for (size_t i = 0; i < r.episode_returns.size(); ++i) {
      ++episodes_;
      recent_returns_.push_back(r.episode_returns[i]);
      recent_lengths_.push_back(double(r.episode_lengths[i]));
      if (recent_returns_.size() > 100) recent_returns_.pop_front(), recent_lengths_.pop_front();
      if (!dir.empty()) {
        AppendLine(dir + "/monitor.csv", std::to_string(steps_) + "," + FormatValue(r.episode_returns[i]) + "," +
                                             std::to_string(r.episode_lengths[i]) + "," + FormatValue(elapsed_s_));
      }
    }
    if (!run_dir.empty() && config_.checkpoint_every > 0 && steps_ >= next_checkpoint_ &&
        steps_ < config_.total_steps) {
      FinishEvaluation();  // the checkpoint holds every evaluation up to its step, and the eval env is idle
      SaveCheckpoint(run_dir + "/checkpoint.pt");  // every worker takes part; the writer writes
      last_checkpoint_ = steps_;
      while (next_checkpoint_ <= steps_) next_checkpoint_ += config_.checkpoint_every;
    }
  }
  if (steps_ >= next_eval_) {  // the final policy, when it falls on the schedule (eval_every divides steps)
    if (writer()) StartEvaluation(with_hooks());
    while (next_eval_ <= steps_) next_eval_ += config_.eval_every;
  }
  FinishEvaluation();
  if (!run_dir.empty()) SaveCheckpoint(run_dir + "/checkpoint.pt");
  if (!dir.empty()) SavePolicyFile(*agent_, dir + "/policy.pt");
}

std::string Trainer::ProgressHeader() const {
  std::string header;
  for (size_t i = 0; i < csv_keys_.size(); ++i) header += (i ? "," : "") + csv_keys_[i];
  return header + "\n";
}

std::string Trainer::MonitorHeader() const {
  const nlohmann::json monitor_header = {{"env_id", eval_env_->spec().id}};
  return "#" + monitor_header.dump() + "\ntotal_steps,r,l,t\n";
}

namespace {
std::string ArchiveBytes(torch::serialize::OutputArchive& archive) {
  std::string bytes;
  archive.save_to([&bytes](const void* data, size_t n) {
    bytes.append(static_cast<const char*>(data), n);
    return n;
  });
  return bytes;
}
}  // namespace

void Trainer::SaveCheckpoint(const std::string& path) const {
  torch::serialize::OutputArchive archive, agent;
  agent_->Save(agent);
  if (parallel()) {  // every worker's agent, at rank 0: "agent" is rank 0's, "agent_rank<r>" the others' bytes
    torch::serialize::OutputArchive own;  // save_to finishes an archive: a second one for the bytes
    agent_->Save(own);
    const std::vector<std::string> agents = comm_->Gather(ArchiveBytes(own), 0);
    if (!writer()) return;
    archive.write("ranks", torch::tensor(static_cast<int64_t>(agents.size())));
    for (size_t r = 1; r < agents.size(); ++r) {
      torch::Tensor bytes = torch::empty({static_cast<int64_t>(agents[r].size())}, torch::kUInt8);
      std::memcpy(bytes.data_ptr<uint8_t>(), agents[r].data(), agents[r].size());
      archive.write("agent_rank" + std::to_string(r), bytes);
    }
  }
  archive.write("agent", agent);
  if (learner_ != nullptr) {  // under "hooks", the key of checkpoints written before the seam
    torch::serialize::OutputArchive learner;
    learner_->Save(learner);
    archive.write("hooks", learner);
  }
  WriteEnvState(archive, "eval_env", eval_env_->GetState());
  archive.write("trainer_counters",
                torch::tensor(std::vector<int64_t>{steps_, iterations_, episodes_, next_eval_, next_checkpoint_}));
  archive.write("trainer_elapsed", torch::tensor(elapsed_s_, torch::kFloat64));
  archive.write("trainer_best_eval", torch::tensor(best_eval_, torch::kFloat64));
  archive.write("trainer_recent_returns", torch::tensor(std::vector<double>(recent_returns_.begin(), recent_returns_.end()), torch::kFloat64));
  archive.write("trainer_recent_lengths", torch::tensor(std::vector<double>(recent_lengths_.begin(), recent_lengths_.end()), torch::kFloat64));
  std::vector<double> evals;
  for (const auto& e : evals_) evals.insert(evals.end(), {double(e.first), e.second});
  archive.write("trainer_evals", torch::tensor(evals, torch::kFloat64));
  std::vector<double> last_eval;
  for (const auto& kv : last_eval_) last_eval.push_back(kv.second);
  archive.write("trainer_last_eval", torch::tensor(last_eval, torch::kFloat64));
  WriteMetrics(archive, "trainer_last_train", last_train_);
  WriteMetrics(archive, "trainer_last_hooks", last_hooks_);
  // Through <path>.tmp and a rename: a crash never leaves a partial checkpoint, a full disk never a stray temporary.
  ReplaceAtomically(path, [&archive](const std::string& tmp) {
    FileSink sink(tmp);
    archive.save_to([&sink](const void* data, size_t n) {
      sink.Write(data, n);
      return n;
    });
    sink.Close();
  });
}

void Trainer::LoadCheckpoint(const std::string& path) {
  if (!std::ifstream(path)) throw std::invalid_argument("checkpoint " + path + " does not exist");
  try {
    LoadCheckpointEntries(path);
  } catch (const c10::Error& e) {  // a truncated or foreign file: LibTorch's message, without its backtrace
    throw std::invalid_argument("checkpoint " + path + " is damaged or is not a vild checkpoint (" +
                                FirstLine(e.what_without_backtrace()) + "); the run cannot resume from it");
  }
}

void Trainer::LoadCheckpointEntries(const std::string& path) {
  torch::serialize::InputArchive archive, agent;
  archive.load_from(path);
  torch::Tensor ranks_written;
  const int64_t written = archive.try_read("ranks", ranks_written) ? ranks_written.item<int64_t>() : 1;
  const int64_t ranks = comm_ != nullptr ? comm_->size() : 1;
  if (written != ranks) {
    throw std::invalid_argument("checkpoint " + path + " was written by a run on " + std::to_string(written) +
                                " rank(s); resume it on as many (mpirun -np " + std::to_string(written) + "), not " +
                                std::to_string(ranks));
  }
  if (comm_ == nullptr || comm_->rank() == 0) {
    archive.read("agent", agent);
  } else {
    torch::Tensor bytes;
    archive.read("agent_rank" + std::to_string(comm_->rank()), bytes);
    agent.load_from(reinterpret_cast<const char*>(bytes.data_ptr<uint8_t>()), static_cast<size_t>(bytes.numel()));
  }
  agent_->Load(agent);
  if (learner_ != nullptr) {
    torch::serialize::InputArchive learner;
    archive.read("hooks", learner);
    learner_->Load(learner);
  }
  eval_env_->SetState(ReadEnvState(archive, "eval_env"));
  torch::Tensor counters, elapsed, best, returns, lengths, evals, last_eval;
  archive.read("trainer_counters", counters);
  archive.read("trainer_elapsed", elapsed);
  archive.read("trainer_best_eval", best);
  archive.read("trainer_recent_returns", returns);
  archive.read("trainer_recent_lengths", lengths);
  archive.read("trainer_evals", evals);
  archive.read("trainer_last_eval", last_eval);
  const int64_t* c = counters.data_ptr<int64_t>();
  steps_ = c[0], iterations_ = c[1], episodes_ = c[2], next_eval_ = c[3], next_checkpoint_ = c[4];
  elapsed_s_ = elapsed.item<double>();
  best_eval_ = best.item<double>();
  recent_returns_.assign(returns.data_ptr<double>(), returns.data_ptr<double>() + returns.numel());
  recent_lengths_.assign(lengths.data_ptr<double>(), lengths.data_ptr<double>() + lengths.numel());
  evals_.clear();
  for (int64_t i = 0; i + 1 < evals.numel(); i += 2) {
    evals_.emplace_back(static_cast<int64_t>(evals.data_ptr<double>()[i]), evals.data_ptr<double>()[i + 1]);
  }
  last_eval_.clear();
  if (last_eval.numel() >= 3) {
    const double* v = last_eval.data_ptr<double>();
    last_eval_ = {{"eval/mean_reward", v[0]}, {"eval/std_error", v[1]}, {"eval/mean_ep_length", v[2]}};
    for (int64_t i = 3; i < last_eval.numel(); ++i) last_eval_.emplace_back("eval/context_" + std::to_string(i - 3), v[i]);
  }
  last_train_ = ReadMetrics(archive, "trainer_last_train");
  last_hooks_ = ReadMetrics(archive, "trainer_last_hooks");
}

}  // namespace vild::rl
