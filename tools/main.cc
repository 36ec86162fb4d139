// vild: command-line front end. The only place that parses argv or prints usage.
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>
#include <torch/version.h>

#include "cli_util.h"
#include "commands.h"
#include "vild/core/runtime.h"

int main(int argc, char** argv) {
  vild::ConfigureRuntime();
  CLI::App app{"vild: imitation learning from demonstrations of diverse quality (VILD, ICML 2020)"};
  app.require_subcommand(1);
  // The libraries that set the speed, for bug reports and benchmark notes.
  app.set_version_flag("--version", [] {
    return "vild 0.1.0 (LibTorch " TORCH_VERSION ", " + vild::cli::RuntimeLabel() + ")";
  });
  vild::cli::AddEnvsCommand(app);
  vild::cli::AddDemoCommand(app);
  vild::cli::AddBenchCommand(app);
  vild::cli::AddRlCommands(app);
  vild::cli::AddDataCommands(app);
  vild::cli::AddDataGenerateCommand(app);
  vild::cli::AddTrainCommand(app);
  vild::cli::AddScoreCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "vild: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
