// vild: command-line front end. The only place that parses argv or prints usage.
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>
#include <c10/util/Exception.h>
#include <torch/version.h>

#include "cli_util.h"
#include "commands.h"
#include "vild/core/files.h"
#include "vild/core/runtime.h"
#include "vild_git_commit.h"

int main(int argc, char** argv) {
  vild::ConfigureRuntime();
  CLI::App app{"vild: imitation learning from demonstrations of diverse quality (VILD, ICML 2020)"};
  app.require_subcommand(1);
  // The libraries that set the speed, for bug reports and benchmark notes.
  app.set_version_flag("--version", [] {
    return "vild 0.1.0 (commit " VILD_GIT_COMMIT ", LibTorch " TORCH_VERSION ", " + vild::cli::RuntimeLabel() + ")";
  });
  vild::cli::AddEnvsCommand(app);
  vild::cli::AddDemoCommand(app);
  vild::cli::AddBenchCommand(app);
  vild::cli::AddRlCommands(app);
  vild::cli::AddDataCommands(app);
  vild::cli::AddDataGenerateCommand(app);
  vild::cli::AddTrainCommand(app);
  vild::cli::AddScoreCommand(app);
  vild::cli::AddSweepCommand(app);
  vild::cli::AddTableCommand(app);
  vild::cli::AddReportCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // A usage error: the documented prefix, the flag and value in CLI11's words, exit status 2 (as getopt tools do).
    std::cerr << "vild: error: " << e.what() << "\nRun with --help for more information.\n";
    return 2;
  } catch (const c10::Error& e) {  // LibTorch's message without its backtrace
    std::cerr << "vild: error: " << vild::FirstLine(e.what_without_backtrace()) << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "vild: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
