#pragma once
// Drives an Agent for N env steps with the paper's evaluation protocol and SB3's outputs: progress.csv with
// SB3 key names, monitor.csv per training episode, evaluations every `eval_every` steps (10 greedy episodes
// on a separate env instance), atomic checkpoints that resume bit-identically, and the best model by eval.
// An eval env with an EpisodeContext (env/wrappers.h) is evaluated per context: eval_episodes for each, the mean
// over contexts as eval/mean_reward and each context's mean as eval/context_<c> (InfoGAIL's protocol).

#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vild/core/tensorboard.h"
#include "vild/rl/agent.h"
#include "vild/rl/reward_learner.h"

namespace vild::rl {

struct TrainerConfig {
  int64_t total_steps = 1000000;      // env steps to train for
  int64_t eval_every = 10000;         // evaluate when the step count crosses a multiple (and at step 0)
  int eval_episodes = 10;             // greedy episodes per evaluation
  int64_t checkpoint_every = 100000;  // write checkpoint.pt when the step count crosses a multiple (0: only at the end)
  // Evaluate a snapshot of the policy on a second thread while training goes on: the same numbers and rows
  // (each row is written once its evaluation ends), the protocol's 10 greedy episodes off the critical path.
  bool eval_async = true;
  // Also write each progress.csv row as a TensorBoard event (<out_dir>/events.out.tfevents.*, vild/core/tensorboard.h).
  bool tensorboard = true;
  std::string out_dir;                // run directory (created); empty: no files
  void Validate() const;
};

// One line of progress for a console reporter (progress bar or plain lines), after each logged row.
struct ProgressInfo {
  int64_t steps = 0;
  int64_t total_steps = 0;
  double fps = 0.0;
  double elapsed_s = 0.0;
  double last_eval_return = 0.0;
  bool has_eval = false;
};

// Keeps the header lines of a CSV file and the complete rows whose first column (total steps) is <= steps, rewriting
// the file through a temporary and a rename. False (and nothing written) when the file is missing or shorter than
// its header.
bool TruncateCsvAfter(const std::string& path, int64_t steps, int header_lines);

// A CSV written under another header (a run resumed by a binary that logs other columns): rewrites it under the
// columns `keys` followed by its own columns that `keys` lacks, each value kept under its name. Returns that
// column list (`keys` itself when the header already equals it or the file does not exist).
std::vector<std::string> AlignCsvColumns(const std::string& path, std::vector<std::string> keys);

class Trainer {
 public:
  // `eval_env` is a separate instance, seeded once and never reseeded (the reference code's protocol).
  Trainer(const TrainerConfig& config, std::unique_ptr<Agent> agent, std::unique_ptr<Env> eval_env, uint64_t seed);

  // Trains until total_steps; resumes from `out_dir/checkpoint.pt` when `resume` is true.
  void Run(bool resume = false);
  void set_progress_callback(std::function<void(const ProgressInfo&)> cb) { progress_ = std::move(cb); }
  // Not owned; set before Run. The trainer updates it on every batch an agent update is due on and hands the
  // agent its reward instead of the env's; its MetricKeys become progress.csv columns.
  void set_reward_learner(RewardLearner* learner);
  // Data-parallel training (issue 34), set before Run with the agent's own set_collective: the step count is every
  // worker's; the reward learner trains on (and rewards) the whole batch gathered from all workers, so every
  // worker's learner stays identical without a reduction of its own; rank 0 alone evaluates and writes the files,
  // and its checkpoint holds every worker's agent (training env, collector and generator states) so the run resumes
  // bit-identically under the same number of ranks (another number is an error naming both).
  void set_collective(Collective* comm) { comm_ = comm; }

  Agent& agent() { return *agent_; }
  int64_t steps() const { return steps_; }
  double best_eval_return() const { return best_eval_; }
  const std::vector<std::pair<int64_t, double>>& eval_history() const { return evals_; }

  void SaveCheckpoint(const std::string& path) const;
  void LoadCheckpoint(const std::string& path);

 private:
  using Row = std::map<std::string, double>;
  // An evaluation under way: its step's row (eval columns filled when it ends) and the policy it evaluates.
  struct PendingEval {
    int64_t steps = 0;
    Row row;
    std::string policy;  // serialised snapshot, written as best_model.pt if it wins
    std::future<EvalResult> result;
  };
  // Snapshots the policy and evaluates it (on a second thread with eval_async); the step's row waits for it.
  void StartEvaluation(const Metrics& train);
  // Waits for the pending evaluation (if any), then records it and writes its row.
  void FinishEvaluation();
  Row MakeRow(const Metrics& train) const;
  void WriteRow(Row row);
  void LoadCheckpointEntries(const std::string& path);  // LoadCheckpoint without its error translation
  std::string ProgressHeader() const;  // progress.csv's header line
  std::string MonitorHeader() const;   // monitor.csv's two header lines

  TrainerConfig config_;
  std::unique_ptr<Agent> agent_;
  std::unique_ptr<Env> eval_env_;
  std::function<void(const ProgressInfo&)> progress_;
  RewardLearner* learner_ = nullptr;
  int64_t steps_ = 0;
  int64_t iterations_ = 0;
  int64_t episodes_ = 0;
  int64_t next_eval_ = 0;
  int64_t next_checkpoint_ = 0;
  int64_t last_checkpoint_ = -1;  // the step of the checkpoint on disk (-1: none yet)
  double elapsed_s_ = 0.0;  // training wall time before this process (resume) plus this process's
  double best_eval_ = -1e300;
  std::deque<double> recent_returns_;  // last 100 training episodes (rollout/ep_rew_mean)
  std::deque<double> recent_lengths_;
  std::vector<std::pair<int64_t, double>> evals_;
  Metrics last_eval_;
  int eval_contexts_ = 0;  // the eval env's contexts (0: none)
  // The latest update's train/* columns and the reward learner's columns: every row repeats them, so the checkpoint keeps
  // them too (a resumed run's first row then equals a straight run's).
  Metrics last_train_, last_hooks_;
  std::vector<std::string> csv_keys_;
  std::unique_ptr<TensorBoardWriter> tensorboard_;  // when out_dir is set and config_.tensorboard
  std::optional<PendingEval> pending_;
  Collective* comm_ = nullptr;
  bool writer() const { return comm_ == nullptr || comm_->rank() == 0; }  // evaluates and writes the run's files
  bool parallel() const { return comm_ != nullptr && comm_->size() > 1; }
};

}  // namespace vild::rl
