// `vild sweep [GRID] [...]`: a grid of `vild train` jobs, N at a time, resumable (vild/exp/sweep.h). Thin: the
// flags become a SweepGrid, the library runs it, this file prints its status.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <thread>
#include <string>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "vild/exp/sweep.h"
#ifdef VILD_WITH_MPI
#include "vild/exp/sweep_mpi.h"
#endif

namespace vild::cli {

namespace {

struct SweepArgs {
  std::string grid;
  std::string out;
  std::string data;
  std::vector<std::string> envs, noise, methods, seeds;
  std::string steps;
  int jobs = 1;
  int threads_per_job = 0;
  bool status_only = false;
};

template <class T, class Key>
std::vector<T> Only(const std::vector<T>& items, const std::vector<std::string>& keep, Key key, const char* flag) {
  if (keep.empty()) return items;
  std::vector<T> out;
  for (const std::string& k : keep) {
    bool found = false;
    for (const T& item : items) {
      if (key(item) == k) {
        out.push_back(item);
        found = true;
      }
    }
    if (!found) throw std::invalid_argument(std::string(flag) + " " + k + ": not in the grid");
  }
  return out;
}

exp::SweepGrid GridOf(const SweepArgs& a) {
  exp::SweepGrid g;
  if (!a.grid.empty()) {
    g = exp::LoadSweepGrid(a.grid);
    // With a grid file, --env/--noise/--method pick a slice of it.
    g.tasks = Only(g.tasks, a.envs, [](const exp::SweepTask& t) { return t.env; }, "--env");
    if (!a.noise.empty()) {
      for (exp::SweepTask& t : g.tasks) {
        std::vector<std::string> kept;
        for (const std::string& n : t.noise) {
          for (const std::string& k : a.noise) {
            if (n == k) kept.push_back(n);
          }
        }
        t.noise = kept;
      }
      std::vector<exp::SweepTask> nonempty;
      for (const exp::SweepTask& t : g.tasks) {
        if (!t.noise.empty()) nonempty.push_back(t);
      }
      g.tasks = nonempty;
    }
    g.methods = Only(g.methods, a.methods, [](const exp::SweepMethod& m) { return m.name; }, "--method");
  } else {
    if (a.envs.empty()) throw std::invalid_argument("give a grid file (e.g. configs/sweeps/table3.yaml) or --env");
    for (const std::string& e : a.envs) g.tasks.push_back({e, a.noise.empty() ? std::vector<std::string>{"gaussian"} : a.noise});
    for (const std::string& m : a.methods) g.methods.push_back({m, m, {}});
    if (g.methods.empty()) g.methods.push_back({"vild", "vild", {}});
    g.seeds = {1};
    g.data_dir = VILD_DATASETS_DIR;
    g.out_dir = "runs/sweep";
  }
  if (!a.seeds.empty()) {  // "1-5", "1,2,3": the grid file's syntax
    std::string spec;
    for (const std::string& s : a.seeds) spec += (spec.empty() ? "" : ",") + s;
    g.seeds = exp::ParseSeedList(spec, "--seeds");
  }
  if (!a.data.empty()) g.data_dir = std::filesystem::absolute(a.data).lexically_normal().string();
  if (!a.out.empty()) g.out_dir = a.out;
  if (!a.steps.empty()) g.steps = exp::ParseStepCount(a.steps, "--steps");
  g.Validate(a.grid.empty() ? "vild sweep" : a.grid);
  return g;
}

std::string Line(const exp::SweepJob& job, const exp::JobStatus& s) {
  char buf[512];
  std::string detail;
  if (s.state == exp::JobState::kFailed) {
    detail = s.error;
  } else if (s.total_steps > 0 && s.state != exp::JobState::kPending) {
    std::snprintf(buf, sizeof buf, "%lld/%lld (%.1f%%)  eval %.1f", static_cast<long long>(s.steps),
                  static_cast<long long>(s.total_steps), 100.0 * s.steps / s.total_steps, s.last_eval);
    detail = buf;
  }
  std::snprintf(buf, sizeof buf, "  %-11s %-44s ", exp::JobStateName(s.state), job.id.c_str());
  return buf + detail;
}

std::string Counts(const std::vector<exp::JobStatus>& st) {
  std::map<exp::JobState, int> n;
  for (const exp::JobStatus& s : st) ++n[s.state];
  char buf[256];
  std::snprintf(buf, sizeof buf, "%zu jobs: %d done, %d running, %d interrupted, %d pending, %d failed", st.size(),
                n[exp::JobState::kDone], n[exp::JobState::kRunning], n[exp::JobState::kInterrupted],
                n[exp::JobState::kPending], n[exp::JobState::kFailed]);
  return buf;
}

// `executor`: null for local child processes (--jobs at a time), else the MPI ranks'.
void RunSweepCommand(const SweepArgs& a, const std::string& self, exp::JobExecutor* executor = nullptr) {
  const exp::SweepGrid grid = GridOf(a);
  const std::vector<exp::SweepJob> jobs = exp::ExpandJobs(grid);
  const std::string budget = grid.steps ? "scaled budget: " + std::to_string(*grid.steps) + " steps per job" : "the configs' budgets";
  if (a.status_only) {
    std::vector<exp::JobStatus> st;
    for (const exp::SweepJob& j : jobs) st.push_back(exp::ReadJobStatus(j));
    std::printf("sweep %s (%s): %s\n", grid.out_dir.c_str(), budget.c_str(), Counts(st).c_str());
    for (size_t i = 0; i < jobs.size(); ++i) std::printf("%s\n", Line(jobs[i], st[i]).c_str());
    return;
  }
  exp::SweepOptions options;
  options.jobs = a.jobs;
  options.threads_per_job = a.threads_per_job;
  options.vild_exe = self;
  options.executor = executor;
  if (executor != nullptr) options.jobs = executor->slots();
  // Under mpirun rank 0's stdout is OpenMPI's pty even when mpirun's output goes to a file: plain lines there.
  const bool tty = executor == nullptr && ::isatty(STDOUT_FILENO) != 0;
  std::printf("sweep %s: %zu jobs, %d at a time (%s)\n", grid.out_dir.c_str(), jobs.size(), options.jobs, budget.c_str());
  std::fflush(stdout);
  std::vector<exp::JobState> shown(jobs.size(), exp::JobState::kPending);
  bool first = true;
  double last_progress = 0.0;
  const exp::SweepSummary summary = exp::RunSweep(
      grid, options, [&](const std::vector<exp::SweepJob>& js, const std::vector<exp::JobStatus>& st, double t) {
        if (tty) {  // redraw: one line per job
          std::printf("\033[H\033[J%s  elapsed %s\n", Counts(st).c_str(), FormatDuration(t).c_str());
          for (size_t i = 0; i < js.size(); ++i) std::printf("%s\n", Line(js[i], st[i]).c_str());
        } else {  // a log: each job's changes, and the running ones' progress every minute
          const bool progress = t - last_progress >= 60.0;
          for (size_t i = 0; i < js.size(); ++i) {
            if ((first && st[i].state != exp::JobState::kPending) || st[i].state != shown[i] ||
                (progress && st[i].state == exp::JobState::kRunning)) {
              std::printf("[%s] %s\n", FormatDuration(t).c_str(), Line(js[i], st[i]).c_str());
            }
            shown[i] = st[i].state;
          }
          if (progress) last_progress = t;
          first = false;
        }
        std::fflush(stdout);
      });
  std::printf("sweep %s: %d of %zu jobs done, %d failed (%d run by this call)\n", grid.out_dir.c_str(), summary.done,
              jobs.size(), summary.failed, summary.started);
  if (summary.failed > 0) throw std::runtime_error(std::to_string(summary.failed) + " jobs failed: `vild sweep ... --status` lists them");
}

#ifdef VILD_WITH_MPI
// Under mpirun: rank 0 runs the sweep and hands jobs to every rank (itself included); the others serve jobs. A
// node's cores are shared by its ranks (--threads-per-job overrides).
void RunSweepUnderMpi(SweepArgs a, const std::string& self) {
  if (exp::MpiRank() != 0) {
    if (!a.status_only) exp::ServeMpiJobs(self);
    exp::FinalizeMpi();
    return;
  }
  if (a.threads_per_job == 0) {
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    a.threads_per_job = std::max(1, cores / exp::MpiLocalSize());
  }
  std::unique_ptr<exp::JobExecutor> executor = exp::MakeMpiJobExecutor(self);
  try {
    RunSweepCommand(a, self, a.status_only ? nullptr : executor.get());
  } catch (const std::exception& e) {
    if (executor->running() > 0) {  // ranks still busy: end them all rather than leave them waiting
      std::fprintf(stderr, "vild: error: %s\n", e.what());
      exp::AbortMpi(1);
    }
    executor.reset();  // tells the other ranks to stop
    exp::FinalizeMpi();
    throw;
  }
  executor.reset();
  exp::FinalizeMpi();
}
#endif

}  // namespace

void AddSweepCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("sweep", "Run a grid of tasks x noise types x methods x seeds, N jobs at a time; "
                                          "restarted, it skips finished jobs and resumes interrupted ones");
  auto a = std::make_shared<SweepArgs>();
  cmd->add_option("grid", a->grid, "Grid file (YAML; configs/sweeps/table3.yaml is the paper's Table 3)");
  cmd->add_option("--out", a->out, "Root of the run directories (default: the grid's `out`, else runs/sweep)");
  cmd->add_option("--data", a->data, "Dataset directory, <env>_<noise>.h5 (default: the grid's, else datasets/)");
  cmd->add_option("--env", a->envs, "Env ids (without a grid: the tasks; with one: a slice of it)");
  cmd->add_option("--noise", a->noise, "Noise types gaussian | tsd | pd-gain (default gaussian)");
  cmd->add_option("--method", a->methods, "Methods (`vild train --algo` names; with a grid: its method names)");
  cmd->add_option("--seeds", a->seeds, "Seeds, e.g. 1-5 or 1,2,3 (default: the grid's, else 1)");
  cmd->add_option("--steps", a->steps, "A scaled budget for every job, e.g. 1M or 1e6 (labelled as scaled)");
  cmd->add_option("--jobs,-j", a->jobs, "Jobs at a time")->capture_default_str()->check(CLI::Range(1, 1024));
  cmd->add_option("--threads-per-job", a->threads_per_job, "Threads per job (default: cores / jobs)")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("--status", a->status_only, "Print every job's status and exit (runs nothing)");
  cmd->callback([a] {
    std::error_code ec;
    const std::string self = std::filesystem::read_symlink("/proc/self/exe", ec).string();
    if (ec) throw std::runtime_error("cannot find the vild binary (/proc/self/exe): " + ec.message());
#ifdef VILD_WITH_MPI
    if (exp::InitMpiIfLaunched()) return RunSweepUnderMpi(*a, self);
#endif
    RunSweepCommand(*a, self);
  });
}

}  // namespace vild::cli
