#pragma once
// The CLI's subcommands: each registers its options on the app and runs when selected.

#include <CLI/CLI.hpp>

namespace vild::cli {

void AddEnvsCommand(CLI::App& app);
void AddDemoCommand(CLI::App& app);
void AddBenchCommand(CLI::App& app);
void AddRlCommands(CLI::App& app);

}  // namespace vild::cli
