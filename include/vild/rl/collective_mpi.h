#pragma once
// The data-parallel Collective on MPI_COMM_WORLD (builds with VILD_MPI): sums with MPI_Allreduce, broadcasts with
// MPI_Bcast. MPI must be initialised (vild/exp/sweep_mpi.h's InitMpiIfLaunched, or MPI_Init) and stays so while
// the object is used.

#include "vild/rl/collective.h"

namespace vild::rl {

class MpiCollective : public Collective {
 public:
  MpiCollective();
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void SumInPlace(double* data, size_t n) override;
  void SumInPlace(float* data, size_t n) override;
  void Broadcast(float* data, size_t n, int root) override;
  std::vector<std::string> Gather(const std::string& bytes, int root) override;

 private:
  int rank_ = 0, size_ = 1;
};

}  // namespace vild::rl
