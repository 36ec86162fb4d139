#pragma once
// Data-parallel training of one run across processes (issue 34): each of R workers steps its own envs for its
// share of the batch, and the updates combine what the workers computed with sums over all of them (the scheme of
// OpenAI baselines' TRPO-MPI). The RL code sees only this interface; the MPI implementation lives apart
// (vild/rl/collective_mpi.h, builds with VILD_MPI). A null Collective* means one process: no reductions.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace vild::rl {

class Collective {
 public:
  virtual ~Collective() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Element-wise sums over the workers, in place; every worker gets the same bits.
  virtual void SumInPlace(double* data, size_t n) = 0;
  virtual void SumInPlace(float* data, size_t n) = 0;
  // Worker `root`'s values to everyone.
  virtual void Broadcast(float* data, size_t n, int root) = 0;
  // Every worker's bytes at `root` (in rank order; empty elsewhere): the checkpoint of a data-parallel run, which
  // rank 0 writes with every worker's agent in it. The default goes through SumInPlace (one float per byte); MPI
  // gathers directly.
  virtual std::vector<std::string> Gather(const std::string& bytes, int root);
};

// The helpers the updates use; each is the identity (no call) when `c` is null or has one worker.
double Sum(Collective* c, double v);
// Sum over workers of a f32 tensor (copied to a contiguous f32 tensor first); same shape.
torch::Tensor Sum(Collective* c, const torch::Tensor& t);
// The mean over all workers' rows of a quantity each worker computed as a mean over its own `rows` rows:
// sum_r rows_r x_r / sum_r rows_r (exact for any split).
double RowMean(Collective* c, double local_mean, int64_t rows);
torch::Tensor RowMean(Collective* c, const torch::Tensor& local_mean, int64_t rows);
// Every worker's rows of `local` (the same trailing shape on all), concatenated in rank order, on every worker;
// `offset` (optional) receives the index of this worker's first row. Exact: the rows are copied, not summed.
torch::Tensor AllGatherRows(Collective* c, const torch::Tensor& local, int64_t* offset = nullptr);
// Every worker's values, concatenated in rank order, on every worker.
std::vector<double> AllGather(Collective* c, const std::vector<double>& local);
// Replaces each parameter's gradient, a mean over this worker's `rows` rows, with the mean over all the workers'
// rows, in one reduction (the gradients and the row count in one buffer). A missing gradient counts as zeros.
void MeanGradients(Collective* c, const std::vector<torch::Tensor>& params, int64_t rows);
// Rank 0's parameter values to every worker (the start of a data-parallel run).
void BroadcastParameters(Collective* c, const std::vector<torch::Tensor>& params);
// Over the workers, the sum of each one's largest |difference| between its parameters and rank 0's: the same on
// every worker, 0 exactly when all are identical (the periodic check that the workers have not drifted apart).
double ParameterDivergence(Collective* c, const std::vector<torch::Tensor>& params);
// The updates between the workers' parameter checks (CheckWorkersAgree) in TRPO and PPO.
inline constexpr int64_t kAgreementCheckEvery = 20;
// Throws std::runtime_error naming `who` and `update` when the workers' parameters are not identical (no call and
// no check for a null or one-worker `c`).
void CheckWorkersAgree(Collective* c, const std::vector<torch::Tensor>& params, const std::string& who, int64_t update);

}  // namespace vild::rl
