#pragma once
// Helpers shared by the CLI's training commands.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "vild/config/rl_config.h"
#include "vild/il/run.h"
#include "vild/core/files.h"
#include "vild/exp/progress.h"
#include "vild/rl/agent.h"
#include "vild/rl/sac.h"
#include "vild/rl/trainer.h"

namespace vild::cli {

std::string FormatDuration(double seconds);  // h:mm:ss
double Median(std::vector<double> v);
// A progress bar on a terminal; plain lines (one per logged row) otherwise.
std::function<void(const rl::ProgressInfo&)> MakeReporter();
// Fills each replay with the same `steps` uniform-random transitions of `env` (the benchmarks' warm data).
void FillReplaysWithRandomTransitions(Env& env, uint64_t seed, int steps, const std::vector<rl::Sac*>& sacs);
// The options `vild rl` and `vild train` share.
struct RunArgs {
  std::string env;
  std::string steps;  // "": the config's; else a positive integer, also written as 1e6
  uint64_t seed = 0;
  std::string out;
  std::string config;
  std::vector<std::string> overrides;
  std::string resume;
  std::string init_policy;
  int threads = 1;
};
// Registers RunArgs' options on `cmd`; `config_help` and `init_help` describe --config and --init-policy.
void AddRunOptions(CLI::App& cmd, RunArgs& args, const std::string& config_help, const std::string& init_help);
// With --resume the run continues with its own config.yaml: any of `flags` given on `cmd` is an error.
void RejectWithResume(const CLI::App& cmd, const RunArgs& args, const std::vector<std::string>& flags);
// Option checks: a seed is an integer in [0, 2^64 - 1] (no wrap-around of -1); a count is a positive integer,
// also written as 1e6.
const CLI::Validator& SeedCheck();
const CLI::Validator& CountCheck();
// The run request of those options (--steps as a `steps=` override after the --set ones).
il::RunRequest ToRunRequest(const RunArgs& args);
// Under `mpirun -np R` (R > 1, a build with VILD_MPI): the data-parallel workers of one run (MPI initialised once;
// ranks other than 0 send stdout to /dev/null); otherwise null.
rl::Collective* DataParallelWorkers();
// The end of a data-parallel run on every rank (MPI_Finalize); nothing for null.
void EndDataParallel(rl::Collective* comm);
// "" or ", data-parallel on R ranks (each collects 1/R of every batch)" for a command's first line.
std::string DataParallelLabel(const rl::Collective* comm);
// --init-policy as an absolute path for config.yaml ("" when not given); throws when combined with --resume.
std::string InitPolicyArg(const std::string& init_policy, const std::string& resume);
// The BLAS kernels and malloc in use, for benchmark headers: "BLAS OpenBLAS SkylakeX, malloc tcmalloc".
std::string RuntimeLabel();

using exp::MeanOfLast;  // vild/exp/progress.h: the last-100 mean of the paper's score
using vild::WriteTextAtomically;  // vild/core/files.h

}  // namespace vild::cli
