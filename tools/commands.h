#pragma once
// The CLI's subcommands: each registers its options on the app and runs when selected.

#include <CLI/CLI.hpp>

namespace vild::cli {

void AddEnvsCommand(CLI::App& app);
void AddDemoCommand(CLI::App& app);
void AddBenchCommand(CLI::App& app);
void AddBenchVildCommand(CLI::App& bench);  // `vild bench vild`, under `bench`
void AddBenchMethodsCommand(CLI::App& bench);  // `vild bench methods`, under `bench`
void AddBenchPolicyCommand(CLI::App& bench);  // `vild bench policy`, under `bench`
void AddBenchMpiCommand(CLI::App& bench);  // `vild bench mpi`, under `bench` (builds with VILD_MPI)
void AddRlCommands(CLI::App& app);
// `vild data info` and `vild data import`, in the `data` group.
void AddDataCommands(CLI::App& app);
// The `data` subcommand group, created on first use, so that other files attach their subcommands to it
// (issue 4: `vild data generate` attaches to it).
CLI::App* DataCommand(CLI::App& app);
void AddDataGenerateCommand(CLI::App& app);  // `vild data generate`
void AddTrainCommand(CLI::App& app);
void AddScoreCommand(CLI::App& app);  // `vild score RUN...`
void AddSweepCommand(CLI::App& app);  // `vild sweep [GRID]`
void AddTableCommand(CLI::App& app);  // `vild table RUNS...`
void AddReportCommand(CLI::App& app);  // `vild report RUNS...`

}  // namespace vild::cli
