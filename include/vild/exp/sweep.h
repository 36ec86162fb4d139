#pragma once
// Sweeps: the experiment grid of tasks x noise types x methods x seeds (Table 3 of the paper is one), each job a
// `vild train` run in its own directory, N at a time, resumable. The grid is a constant model (SweepGrid); the
// state of a sweep is only what its run directories hold, so a killed sweep restarted with the same command
// finds every job where it stopped. docs/sweeps.md describes the file format and the layout.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vild/exp/job_executor.h"

namespace vild::exp {

// One task: an env and the noise types of its demonstration sets.
struct SweepTask {
  std::string env;                 // registry id, e.g. "HalfCheetah-v2"
  std::vector<std::string> noise;  // "gaussian" | "tsd" | "pd-gain"; each a dataset <data>/<env>_<noise>.h5
};

// One column of the table: a method with its settings, e.g. "VILD (w/o IS)" = vild + importance_sampling=none.
struct SweepMethod {
  std::string name;                   // column and directory name ("vild-nois"); unique in the grid
  std::string algo;                   // `vild train --algo` (default: name)
  std::vector<std::string> overrides; // `--set` assignments
};

struct SweepGrid {
  std::vector<SweepTask> tasks;
  std::vector<SweepMethod> methods;
  std::vector<uint64_t> seeds;
  std::string data_dir = "datasets";  // datasets <data_dir>/<env>_<noise>.h5, generated when missing
  std::string out_dir;                // root of the run directories
  std::optional<int64_t> steps;       // a scaled budget for every job; nullopt: each method config's (the paper's)

  // Throws std::invalid_argument naming `source` and the field: no tasks/methods/seeds, an unknown noise type,
  // a duplicated method name or seed, a name that is not a safe directory name.
  void Validate(const std::string& source) const;
};

// The YAML grid file (configs/sweeps/table3.yaml is one). Relative data/out paths are relative to the file's
// directory. Errors name the file and the key.
SweepGrid LoadSweepGrid(const std::string& path);

// "1-5", "1,2,7", "3": the seeds of a grid file's `seeds` and of `vild sweep --seeds`; errors name `source`.
std::vector<uint64_t> ParseSeedList(const std::string& spec, const std::string& source);

// "5000000", "5e6", "1M", "500k": a grid's `steps` and `vild sweep --steps`; errors name `source`.
int64_t ParseStepCount(const std::string& text, const std::string& source);

// A dataset the grid needs, and how `vild data generate` makes it when it is missing.
struct DataJob {
  std::string env, noise;
  std::string path;                   // <data_dir>/<env>_<noise>.h5
  std::vector<std::string> generate;  // the `vild` arguments that write it (seed 1, the shipped expert)
};

struct SweepJob {
  std::string id;       // "HalfCheetah-v2/gaussian/vild/s1": also the run directory under out_dir
  std::string env, noise, method;
  uint64_t seed = 0;
  std::string demos;    // the dataset file
  std::string run_dir;  // out_dir/id
  std::string log;      // run_dir + ".log": the job's stdout and stderr
  std::vector<std::string> overrides;
  std::string algo;
};

// Every job in grid order (task, noise, method, seed) and the datasets they need (each once).
std::vector<SweepJob> ExpandJobs(const SweepGrid& grid);
std::vector<DataJob> ExpandData(const SweepGrid& grid);

enum class JobState { kPending, kRunning, kInterrupted, kDone, kFailed };
const char* JobStateName(JobState s);  // "pending", "running", "interrupted", "done", "failed"

struct JobStatus {
  JobState state = JobState::kPending;
  int64_t steps = 0;        // env steps logged so far (progress.csv)
  int64_t total_steps = 0;  // the run's planned steps (config.yaml)
  double last_eval = 0.0;   // the latest evaluation return, when steps > 0
  std::string error;        // kFailed: the job log's `vild: error:` line
};

// What the job's run directory and log say: done (report.json), running (another process holds its lock),
// interrupted (a checkpoint, no report), failed (its log ends in an error, no checkpoint newer), else pending.
// The lock probe takes the run directory's lock for an instant; `probe_lock = false` skips it (for a job this
// process started, whose own start it could fail) and never answers kRunning.
JobStatus ReadJobStatus(const SweepJob& job, bool probe_lock = true);

// The last `vild: error:` message in a job's log ("" if none).
std::string LastErrorLine(const std::string& log);

// The `vild` arguments that run the job: a new `train`, or `train --resume` from its checkpoint.
std::vector<std::string> TrainArgs(const SweepJob& job, const SweepGrid& grid, int threads, bool resume);

struct SweepOptions {
  int jobs = 1;                // runs at once
  int threads_per_job = 0;     // 0: the machine's cores / jobs, at least 1
  std::string vild_exe;        // the `vild` binary the jobs run (the CLI passes its own)
  double status_every = 2.0;   // seconds between status callbacks
  // Where the jobs run; null: `jobs` child processes on this machine (LocalJobExecutor). An MPI executor runs them
  // on the ranks of an mpirun instead (its slots() replace `jobs`).
  JobExecutor* executor = nullptr;
};

// One status callback: every job's status, in ExpandJobs order, and the seconds since the sweep started.
using SweepStatusSink = std::function<void(const std::vector<SweepJob>&, const std::vector<JobStatus>&, double)>;

struct SweepSummary {
  int done = 0, failed = 0, started = 0;  // at the end; started: jobs this call ran (new or resumed)
};

// Generates the missing datasets (one at a time), then runs every job that is not done, `jobs` at a time:
// resumed from its checkpoint when it has one, else started afresh (a directory left without a checkpoint is
// cleared first). Jobs another process is running are left to it. Writes <out_dir>/sweep.json (the grid and
// the job list) for `vild table` and `vild report`. Returns when every job has finished or failed.
SweepSummary RunSweep(const SweepGrid& grid, const SweepOptions& options, const SweepStatusSink& status);

}  // namespace vild::exp
