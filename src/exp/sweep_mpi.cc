// Sweeps across MPI ranks (vild/exp/sweep_mpi.h). Messages, all between rank 0 and one other rank:
//   kJob  (0 -> r): the launch, as '\0'-separated fields: index, fresh (0/1), log, args...
//   kExit (r -> 0): index '\0' ok (0/1) '\0' why
//   kStop (0 -> r): empty; the rank leaves ServeMpiJobs.
#include "vild/exp/sweep_mpi.h"

#include <mpi.h>

#include <chrono>
#include <cstdlib>
#include <deque>
#include <stdexcept>
#include <thread>
#include <vector>

namespace vild::exp {

namespace {

enum Tag : int { kJob = 1, kExit = 2, kStop = 3 };

std::string Join(const std::vector<std::string>& fields) {
  std::string s;
  for (size_t i = 0; i < fields.size(); ++i) {
    if (i) s.push_back('\0');
    s += fields[i];
  }
  return s;
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == '\0') {
      out.emplace_back();
    } else {
      out.back().push_back(c);
    }
  }
  return out;
}

void Send(const std::string& payload, int dest, Tag tag) {
  MPI_Send(payload.data(), static_cast<int>(payload.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

// Receives the message `status` announced.
std::string Receive(const MPI_Status& probed) {
  int n = 0;
  MPI_Get_count(&probed, MPI_CHAR, &n);
  std::string payload(static_cast<size_t>(n), '\0');
  MPI_Recv(payload.data(), n, MPI_CHAR, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return payload;
}

class MpiJobExecutor : public JobExecutor {
 public:
  explicit MpiJobExecutor(std::string exe) : local_(std::move(exe), 1), size_(MpiSize()) {
    for (int r = 1; r < size_; ++r) idle_.push_back(r);
  }
  ~MpiJobExecutor() override {
    for (int r = 1; r < size_; ++r) Send("", r, kStop);
  }
  int slots() const override { return size_; }
  size_t running() const override { return remote_running_ + local_.running(); }

  void Start(const JobLaunch& job) override {
    if (!idle_.empty()) {  // the other ranks first: rank 0 also hands out the jobs
      const int r = idle_.front();
      idle_.pop_front();
      std::vector<std::string> fields = {std::to_string(job.index), job.fresh ? "1" : "0", job.log};
      fields.insert(fields.end(), job.args.begin(), job.args.end());
      Send(Join(fields), r, kJob);
      ++remote_running_;
      return;
    }
    if (local_.running() > 0) throw std::runtime_error("sweep: no free rank for a job");
    local_.Start(job);
  }

  std::vector<JobExit> Poll(int wait_ms) override {
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms);
    for (;;) {
      std::vector<JobExit> ended = local_.Reap();
      for (;;) {
        int flag = 0;
        MPI_Status st;
        MPI_Iprobe(MPI_ANY_SOURCE, kExit, MPI_COMM_WORLD, &flag, &st);
        if (!flag) break;
        const std::vector<std::string> f = Split(Receive(st));
        JobExit e;
        e.index = std::stoul(f.at(0));
        e.ok = f.at(1) == "1";
        e.why = f.size() > 2 ? f[2] + " (rank " + std::to_string(st.MPI_SOURCE) + ")" : "";
        ended.push_back(e);
        idle_.push_back(st.MPI_SOURCE);
        --remote_running_;
      }
      if (!ended.empty() || running() == 0 || std::chrono::steady_clock::now() >= until) return ended;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

 private:
  LocalJobExecutor local_;  // rank 0's own slot
  int size_;
  std::deque<int> idle_;
  size_t remote_running_ = 0;
};

}  // namespace

bool InitMpiIfLaunched() {
  if (std::getenv("OMPI_COMM_WORLD_SIZE") == nullptr && std::getenv("PMIX_RANK") == nullptr &&
      std::getenv("PMI_SIZE") == nullptr) {
    return false;
  }
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) MPI_Init(nullptr, nullptr);
  return true;
}

void FinalizeMpi() {
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  if (initialized && !finalized) MPI_Finalize();
}

int MpiRank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int MpiSize() {
  int n = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

int MpiLocalSize() {
  const char* s = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
  const int n = s != nullptr ? std::atoi(s) : 1;
  return n > 0 ? n : 1;
}

void AbortMpi(int code) {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

std::unique_ptr<JobExecutor> MakeMpiJobExecutor(const std::string& exe) {
  return std::make_unique<MpiJobExecutor>(exe);
}

void ServeMpiJobs(const std::string& exe) {
  for (;;) {
    MPI_Status st;
    MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
    const std::string payload = Receive(st);
    if (st.MPI_TAG == kStop) return;
    const std::vector<std::string> f = Split(payload);
    const size_t index = std::stoul(f.at(0));
    JobExit e;
    try {
      const std::vector<std::string> args(f.begin() + 3, f.end());
      e = WaitJob(SpawnJob(exe, args, f.at(2), f.at(1) == "1"), index);
    } catch (const std::exception& ex) {  // could not start: the job fails, the rank serves on
      e.index = index;
      e.ok = false;
      e.why = ex.what();
    }
    Send(Join({std::to_string(e.index), e.ok ? "1" : "0", e.why}), 0, kExit);
  }
}

}  // namespace vild::exp
