// vild: command-line front end. The only place that parses argv or prints usage.
#include <dlfcn.h>
#include <malloc.h>

#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.h"

namespace {

// Process-wide settings measured to matter on 2 vCPUs (issue 3 note): glibc's default 128 KiB trim threshold
// returns every update's freed memory to the kernel and faults it back in (2-3x slower updates), and
// OpenBLAS's own worker threads spin on these small matrices (about 1.6x slower) unless limited to one.
void ConfigureRuntime() {
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  using SetThreads = void (*)(int);
  if (auto* set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) set(1);
}

}  // namespace

int main(int argc, char** argv) {
  ConfigureRuntime();
  CLI::App app{"vild: imitation learning from demonstrations of diverse quality (VILD, ICML 2020)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "vild 0.1.0");
  vild::cli::AddEnvsCommand(app);
  vild::cli::AddDemoCommand(app);
  vild::cli::AddBenchCommand(app);
  vild::cli::AddRlCommands(app);
  vild::cli::AddDataCommands(app);
  // `vild data generate` (issue 4) attaches to the same group (DataCommand) here.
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
