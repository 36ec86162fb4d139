#pragma once
// Where a sweep's jobs run: the seam between RunSweep's bookkeeping (which jobs are left, their status, resume)
// and the processes that run them. LocalJobExecutor forks N child `vild train` processes on this machine;
// the MPI executor (vild/exp/sweep_mpi.h, in builds with VILD_MPI) hands them to the ranks of an mpirun.

#include <sys/types.h>

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace vild::exp {

struct JobLaunch {
  size_t index = 0;               // the job's index in RunSweep's list
  std::vector<std::string> args;  // after the binary: train --algo ... or data generate ...
  std::string log;                // stdout and stderr go here
  bool fresh = true;              // truncate the log (else append: a resumed job)
};

struct JobExit {
  size_t index = 0;
  bool ok = false;  // exited with status 0
  std::string why;  // otherwise: "killed by signal 9", "exited with status 1"
};

class JobExecutor {
 public:
  virtual ~JobExecutor() = default;
  virtual int slots() const = 0;  // jobs at a time
  virtual size_t running() const = 0;
  // Starts a job in a free slot (running() < slots()). Throws std::runtime_error when it cannot.
  virtual void Start(const JobLaunch& job) = 0;
  // The jobs that ended since the last call; waits at most `wait_ms` for the first.
  virtual std::vector<JobExit> Poll(int wait_ms) = 0;
};

// Starts `exe args...` as a child with stdout and stderr appended to `log` (truncated when `fresh`). The child
// dies with this process (PR_SET_PDEATHSIG), so a killed sweep leaves no orphan writing into a run directory.
pid_t SpawnJob(const std::string& exe, const std::vector<std::string>& args, const std::string& log, bool fresh);
// Waits for `pid` (restarting on EINTR) and describes how it ended.
JobExit WaitJob(pid_t pid, size_t index);

class LocalJobExecutor : public JobExecutor {
 public:
  LocalJobExecutor(std::string exe, int slots);
  int slots() const override { return slots_; }
  size_t running() const override { return children_.size(); }
  void Start(const JobLaunch& job) override;
  std::vector<JobExit> Poll(int wait_ms) override;
  // One non-blocking reap of the children (Poll without waiting), for executors built on this one.
  std::vector<JobExit> Reap();

 private:
  std::string exe_;
  int slots_;
  std::map<pid_t, size_t> children_;  // pid -> job index
};

}  // namespace vild::exp
