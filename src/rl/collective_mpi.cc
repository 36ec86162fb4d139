// MpiCollective (vild/rl/collective_mpi.h).
#include "vild/rl/collective_mpi.h"

#include <mpi.h>

#include <climits>
#include <stdexcept>

namespace vild::rl {

namespace {
int Count(size_t n) {
  if (n > static_cast<size_t>(INT_MAX)) throw std::invalid_argument("MpiCollective: more than INT_MAX values");
  return static_cast<int>(n);
}
}  // namespace

MpiCollective::MpiCollective() {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) throw std::runtime_error("MpiCollective: MPI is not initialised");
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

void MpiCollective::SumInPlace(double* data, size_t n) {
  MPI_Allreduce(MPI_IN_PLACE, data, Count(n), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
}

void MpiCollective::SumInPlace(float* data, size_t n) {
  MPI_Allreduce(MPI_IN_PLACE, data, Count(n), MPI_FLOAT, MPI_SUM, MPI_COMM_WORLD);
}

void MpiCollective::Broadcast(float* data, size_t n, int root) {
  MPI_Bcast(data, Count(n), MPI_FLOAT, root, MPI_COMM_WORLD);
}

std::vector<std::string> MpiCollective::Gather(const std::string& bytes, int root) {
  int mine = Count(bytes.size());
  std::vector<int> lengths(static_cast<size_t>(size_), 0), displs(static_cast<size_t>(size_), 0);
  MPI_Gather(&mine, 1, MPI_INT, lengths.data(), 1, MPI_INT, root, MPI_COMM_WORLD);
  std::string all;
  if (rank_ == root) {
    size_t total = 0;
    for (int r = 0; r < size_; ++r) displs[static_cast<size_t>(r)] = Count(total), total += lengths[static_cast<size_t>(r)];
    all.resize(total);
  }
  MPI_Gatherv(bytes.data(), mine, MPI_BYTE, all.data(), lengths.data(), displs.data(), MPI_BYTE, root, MPI_COMM_WORLD);
  std::vector<std::string> out;
  if (rank_ != root) return out;
  for (int r = 0; r < size_; ++r) out.push_back(all.substr(static_cast<size_t>(displs[static_cast<size_t>(r)]), static_cast<size_t>(lengths[static_cast<size_t>(r)])));
  return out;
}

}  // namespace vild::rl
