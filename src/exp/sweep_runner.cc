// RunSweep: the jobs of a grid as child processes of the `vild` binary, N at a time (vild/exp/sweep.h).
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <string_view>
#include <thread>

#include <nlohmann/json.hpp>

#include "vild/core/files.h"
#include "vild/exp/sweep.h"

namespace vild::exp {

namespace fs = std::filesystem;

namespace {

std::string JoinArgs(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) s += (s.empty() ? "" : " ") + a;
  return s;
}

void WriteSweepJson(const SweepGrid& grid, const std::vector<SweepJob>& jobs) {
  nlohmann::json j;
  j["format"] = "vild-sweep";
  j["format_version"] = 1;
  j["data_dir"] = grid.data_dir;
  j["steps"] = grid.steps ? nlohmann::json(*grid.steps) : nlohmann::json(nullptr);  // null: the configs' budgets
  for (const SweepMethod& m : grid.methods) j["methods"].push_back({{"name", m.name}, {"algo", m.algo}, {"set", m.overrides}});
  for (const SweepTask& t : grid.tasks) j["tasks"].push_back({{"env", t.env}, {"noise", t.noise}});
  j["seeds"] = grid.seeds;
  std::set<std::string> ids;
  for (const SweepJob& job : jobs) {
    j["jobs"].push_back({{"id", job.id}, {"env", job.env}, {"noise", job.noise}, {"method", job.method},
                         {"seed", job.seed}, {"demos", job.demos}});
    ids.insert(job.id);
  }
  // Jobs of earlier calls on other slices of the grid (--env, --method, --seeds ...) stay listed, so that
  // `vild table` and `vild report` of the directory see every run in it.
  const fs::path path = fs::path(grid.out_dir) / "sweep.json";
  if (fs::exists(path)) {
    try {
      std::ifstream in(path);
      const nlohmann::json old = nlohmann::json::parse(in);
      for (const auto& job : old.value("jobs", nlohmann::json::array())) {
        if (job.is_object() && !ids.count(job.value("id", std::string()))) j["jobs"].push_back(job);
      }
    } catch (const std::exception&) {  // an unreadable old list is replaced by this call's
    }
  }
  WriteTextAtomically(path.string(), j.dump(1) + "\n");
}

}  // namespace

pid_t SpawnJob(const std::string& exe, const std::vector<std::string>& args, const std::string& log, bool fresh) {
  fs::create_directories(fs::path(log).parent_path());
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (fresh ? O_TRUNC : O_APPEND), 0644);
  if (fd < 0) throw std::runtime_error("cannot create " + log + ": " + std::strerror(errno));
  std::vector<std::string> argv_s = {exe};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  // A job is one process, never a rank: under `mpirun vild sweep` the launcher's variables (OMPI_*, PMIX_*, PMI_*)
  // are left out of its environment, so that the job's `vild train` does not take itself for a data-parallel rank.
  std::vector<char*> envp;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view v(*e);
    if (v.rfind("OMPI_", 0) == 0 || v.rfind("PMIX_", 0) == 0 || v.rfind("PMI_", 0) == 0) continue;
    envp.push_back(*e);
  }
  envp.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd);
    throw std::runtime_error(std::string("cannot start a job: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the sweep died before prctl took effect
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    ::execve(exe.c_str(), argv.data(), envp.data());
    const std::string msg = "vild: error: cannot run " + exe + ": " + std::strerror(errno) + "\n";
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, msg.data(), msg.size());
    ::_exit(127);
  }
  ::close(fd);
  return pid;
}

namespace {
JobExit ExitOf(pid_t pid, int wstatus, size_t index) {
  JobExit e;
  e.index = index;
  e.ok = pid > 0 && WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0;
  if (!e.ok) {
    e.why = WIFSIGNALED(wstatus) ? "killed by signal " + std::to_string(WTERMSIG(wstatus))
                                 : "exited with status " + std::to_string(WEXITSTATUS(wstatus));
  }
  return e;
}
}  // namespace

JobExit WaitJob(pid_t pid, size_t index) {
  int status = 0;
  pid_t r;
  while ((r = ::waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
  }
  return ExitOf(r, status, index);
}

LocalJobExecutor::LocalJobExecutor(std::string exe, int slots) : exe_(std::move(exe)), slots_(std::max(1, slots)) {}

void LocalJobExecutor::Start(const JobLaunch& job) {
  children_[SpawnJob(exe_, job.args, job.log, job.fresh)] = job.index;
}

std::vector<JobExit> LocalJobExecutor::Reap() {
  std::vector<JobExit> ended;
  for (auto it = children_.begin(); it != children_.end();) {
    int wstatus = 0;
    const pid_t r = ::waitpid(it->first, &wstatus, WNOHANG);
    if (r == 0 || (r < 0 && errno == EINTR)) {
      ++it;
      continue;
    }
    ended.push_back(ExitOf(r == it->first ? r : -1, wstatus, it->second));
    it = children_.erase(it);
  }
  return ended;
}

std::vector<JobExit> LocalJobExecutor::Poll(int wait_ms) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms);
  for (;;) {
    std::vector<JobExit> ended = Reap();
    if (!ended.empty() || children_.empty() || std::chrono::steady_clock::now() >= until) return ended;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

SweepSummary RunSweep(const SweepGrid& grid, const SweepOptions& options, const SweepStatusSink& status) {
  grid.Validate("sweep");
  if (options.vild_exe.empty()) throw std::invalid_argument("sweep: no vild binary to run the jobs with");
  LocalJobExecutor local(options.vild_exe, options.jobs);
  JobExecutor& executor = options.executor != nullptr ? *options.executor : local;
  const int slots = executor.slots();
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = options.threads_per_job > 0 ? options.threads_per_job : std::max(1, cores / slots);
  const std::vector<SweepJob> jobs = ExpandJobs(grid);
  fs::create_directories(grid.out_dir);
  WriteSweepJson(grid, jobs);
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };

  std::vector<JobStatus> st(jobs.size());
  for (size_t i = 0; i < jobs.size(); ++i) st[i] = ReadJobStatus(jobs[i]);
  const auto report = [&] {
    if (status) status(jobs, st, elapsed());
  };

  // Datasets first, one at a time (each is a minute or so); a set that cannot be made fails its jobs.
  std::map<std::string, std::string> data_error;  // dataset path -> error
  for (const DataJob& d : ExpandData(grid)) {
    if (fs::exists(d.path)) continue;
    bool needed = false;
    for (size_t i = 0; i < jobs.size(); ++i) needed |= jobs[i].demos == d.path && st[i].state != JobState::kDone;
    if (!needed) continue;
    const std::string log = (fs::path(grid.out_dir) / "data" / (d.env + "_" + d.noise + ".log")).string();
    report();
    std::error_code ec;
    fs::create_directories(fs::path(d.path).parent_path(), ec);
    const pid_t pid = SpawnJob(options.vild_exe, d.generate, log, true);
    if (!WaitJob(pid, 0).ok || !fs::exists(d.path)) {
      const std::string why = LastErrorLine(log);
      data_error[d.path] = "dataset " + d.path + " could not be generated (`vild " + JoinArgs(d.generate) + "`" +
                           (why.empty() ? ", log " + log : ": " + why) + ")";
    }
  }

  std::deque<size_t> queue;
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (st[i].state == JobState::kDone || st[i].state == JobState::kRunning) continue;
    if (data_error.count(jobs[i].demos)) {
      st[i].state = JobState::kFailed;
      st[i].error = data_error[jobs[i].demos];
      continue;
    }
    queue.push_back(i);
  }
  SweepSummary summary;
  std::vector<size_t> running;  // job indices
  auto last_report = std::chrono::steady_clock::now() - std::chrono::hours(1);
  while (!queue.empty() || !running.empty()) {
    while (!queue.empty() && static_cast<int>(executor.running()) < slots) {
      const size_t i = queue.front();
      queue.pop_front();
      const SweepJob& job = jobs[i];
      const bool resume = fs::exists(job.run_dir + "/checkpoint.pt");
      if (!resume && fs::exists(job.run_dir)) fs::remove_all(job.run_dir);  // no checkpoint: nothing to keep
      executor.Start({i, TrainArgs(job, grid, threads, resume), job.log, !resume});
      running.push_back(i);
      st[i] = JobStatus{JobState::kRunning, st[i].steps, st[i].total_steps, st[i].last_eval, ""};
      ++summary.started;
    }
    for (const JobExit& e : executor.Poll(100)) {
      const size_t i = e.index;
      running.erase(std::find(running.begin(), running.end(), i));
      st[i] = ReadJobStatus(jobs[i], /*probe_lock=*/false);  // its process is gone
      if (!e.ok || st[i].state != JobState::kDone) {
        st[i].state = JobState::kFailed;
        if (st[i].error.empty()) st[i].error = (e.ok ? "exited without report.json" : e.why) + " (log " + jobs[i].log + ")";
      }
      last_report = std::chrono::steady_clock::now() - std::chrono::hours(1);  // report each change at once
    }
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - last_report).count() >= options.status_every) {
      for (const size_t i : running) {
        const JobStatus now = ReadJobStatus(jobs[i], /*probe_lock=*/false);  // a probe could fail its start
        st[i].steps = now.steps;
        st[i].total_steps = now.total_steps;
        st[i].last_eval = now.last_eval;
      }
      report();
      last_report = std::chrono::steady_clock::now();
    }
  }
  for (const JobStatus& s : st) {
    summary.done += s.state == JobState::kDone;
    summary.failed += s.state == JobState::kFailed;
  }
  report();
  return summary;
}

}  // namespace vild::exp
