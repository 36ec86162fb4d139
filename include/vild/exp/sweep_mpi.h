#pragma once
// A sweep across the ranks of an mpirun (builds with VILD_MPI): rank 0 runs RunSweep with an MpiJobExecutor that
// hands each job to an idle rank (itself included: its jobs are child processes too, so it stays responsive);
// every other rank serves jobs until rank 0 says stop. Run directories must be on a filesystem all ranks share.
// Resumability is the sweep's own: a killed mpirun, restarted with the same command, skips finished jobs and
// resumes interrupted ones from their checkpoints. OpenMPI ends the whole mpirun when a rank dies, so a dead rank
// costs its job's last checkpoint interval and that job is handed out again on the restart.

#include <memory>
#include <string>

#include "vild/exp/job_executor.h"

namespace vild::exp {

// MPI_Init (once) when this process was started by mpirun (OpenMPI's or PMIx's environment); false otherwise.
bool InitMpiIfLaunched();
void FinalizeMpi();
int MpiRank();
int MpiSize();
// Ranks of this job on this node (OMPI_COMM_WORLD_LOCAL_SIZE; 1 when unknown): a node's cores are shared by them.
int MpiLocalSize();
// Ends every rank (after an error on rank 0, so that workers do not wait for jobs forever).
[[noreturn]] void AbortMpi(int code);

// Rank 0's executor: MpiSize() slots, one per rank. Its destructor tells the other ranks to stop.
std::unique_ptr<JobExecutor> MakeMpiJobExecutor(const std::string& exe);
// Ranks other than 0: run the jobs rank 0 sends, one at a time, until it says stop.
void ServeMpiJobs(const std::string& exe);

}  // namespace vild::exp
