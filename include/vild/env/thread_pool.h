#pragma once
// A small persistent thread pool for ParallelFor over envs: the caller works too, workers spin briefly
// before sleeping (env steps take tens of microseconds, a condition-variable wake-up costs about as much).

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace vild {

class ThreadPool {
 public:
  // `num_threads` counts the caller: 2 means the caller plus one worker.
  explicit ThreadPool(int num_threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return static_cast<int>(workers_.size()) + 1; }
  // Runs fn(i) for i in [0, n); rethrows the first exception on the caller's thread.
  void ParallelFor(int n, const std::function<void(int)>& fn);

 private:
  void WorkerLoop();
  void RunTasks();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  uint64_t generation_ = 0;  // guarded by mutex_; also read relaxed through generation_seen_
  std::atomic<uint64_t> published_{0};
  bool stop_ = false;

  const std::function<void(int)>* fn_ = nullptr;
  int n_ = 0;
  std::atomic<int> next_{0};
  std::atomic<int> pending_workers_{0};  // workers not yet done with the current generation
  std::exception_ptr error_;
  std::mutex error_mutex_;
};

}  // namespace vild
