#pragma once
// N envs stepped together, with auto-reset and the time limit reported as `truncated` (EnvPool / SB3 style).
// Env i is seeded with SeedFor(seed, i); SyncVecEnv and ThreadPoolVecEnv give bit-identical results.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vild/env/registry.h"
#include "vild/env/thread_pool.h"

namespace vild {

// Buffers of one batched step, owned by the VecEnv and overwritten by the next Step.
struct VecStep {
  std::vector<double> obs;             // (N, obs_dim): next observation, the reset one where an episode ended
  std::vector<double> reward;          // (N)
  std::vector<uint8_t> terminated;     // (N): MDP terminal, no bootstrap
  std::vector<uint8_t> truncated;      // (N): time limit, bootstrap from final_obs
  std::vector<double> final_obs;       // (N, obs_dim): last observation of the ended episode, where done
  std::vector<double> episode_return;  // (N): undiscounted env return of the ended episode, where done
  std::vector<int64_t> episode_length; // (N): its length in steps, where done
  bool done(int i) const { return terminated[i] || truncated[i]; }
};

class VecEnv {
 public:
  VecEnv(const std::string& id, int num_envs, uint64_t seed, const EnvOptions& options = {});
  virtual ~VecEnv() = default;
  VecEnv(const VecEnv&) = delete;
  VecEnv& operator=(const VecEnv&) = delete;

  int num_envs() const { return static_cast<int>(envs_.size()); }
  const EnvSpec& spec() const { return envs_[0]->spec(); }
  Env& env(int i) { return *envs_[i]; }

  // Seeds env i with SeedFor(seed, i), resets all and returns the observations (N, obs_dim).
  const std::vector<double>& Reset();
  // actions: (N, act_dim), row-major. Envs whose episode ended are reset automatically.
  const VecStep& Step(Span<const double> actions);
  const std::vector<double>& observations() const { return step_.obs; }

 protected:
  virtual void ParallelFor(int n, const std::function<void(int)>& fn) = 0;

 private:
  void StepOne(int i, const double* action);

  uint64_t seed_;
  std::vector<std::unique_ptr<Env>> envs_;
  std::vector<double> running_return_;  // (N)
  VecStep step_;
};

class SyncVecEnv final : public VecEnv {
 public:
  using VecEnv::VecEnv;

 protected:
  void ParallelFor(int n, const std::function<void(int)>& fn) override {
    for (int i = 0; i < n; ++i) fn(i);
  }
};

class ThreadPoolVecEnv final : public VecEnv {
 public:
  ThreadPoolVecEnv(const std::string& id, int num_envs, uint64_t seed, int num_threads,
                   const EnvOptions& options = {})
      : VecEnv(id, num_envs, seed, options), pool_(num_threads) {}

 protected:
  void ParallelFor(int n, const std::function<void(int)>& fn) override { pool_.ParallelFor(n, fn); }

 private:
  ThreadPool pool_;
};

// num_threads <= 1: SyncVecEnv; otherwise a ThreadPoolVecEnv with that many threads (caller included).
std::unique_ptr<VecEnv> MakeVecEnv(const std::string& id, int num_envs, uint64_t seed, int num_threads,
                                   const EnvOptions& options = {});

}  // namespace vild
