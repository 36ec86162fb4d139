// Helpers shared by the CLI's training commands.
#include "cli_util.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "vild/core/runtime.h"
#ifdef VILD_WITH_MPI
#include "vild/exp/sweep_mpi.h"
#include "vild/rl/collective_mpi.h"
#endif

namespace vild::cli {

namespace fs = std::filesystem;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string InitPolicyArg(const std::string& init_policy, const std::string& resume) {
  if (init_policy.empty()) return "";
  if (!resume.empty()) {
    throw std::invalid_argument("--init-policy starts a new run; --resume continues " + resume + " from its checkpoint");
  }
  return fs::absolute(init_policy).string();
}

namespace {

// The integer a count's text names, or 0 when it names none (negative, zero, a fraction, out of range).
int64_t CountOf(const std::string& text) {
  if (text.empty() || text.find_first_not_of("0123456789eE+.") != std::string::npos) return 0;
  char* end = nullptr;
  errno = 0;
  const double d = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !(d >= 1) || d > 9.0e15 || d != std::floor(d)) return 0;
  return static_cast<int64_t>(d);
}

}  // namespace

const CLI::Validator& SeedCheck() {
  static const CLI::Validator check(
      [](const std::string& text) -> std::string {
        const std::string bad = "'" + text + "' is not a seed (an integer from 0 to 18446744073709551615)";
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return bad;
        errno = 0;
        std::strtoull(text.c_str(), nullptr, 10);
        return errno == ERANGE ? bad : std::string();
      },
      "UINT64");
  return check;
}

const CLI::Validator& CountCheck() {
  static const CLI::Validator check(
      [](const std::string& text) -> std::string {
        return CountOf(text) > 0 ? std::string() : "'" + text + "' is not a positive integer (e.g. 5000000 or 5e6)";
      },
      "COUNT");
  return check;
}

void AddRunOptions(CLI::App& cmd, RunArgs& a, const std::string& config_help, const std::string& init_help) {
  cmd.add_option("--env", a.env, "Env id (see `vild envs`)");
  cmd.add_option("--steps", a.steps, "Env steps, e.g. 5000000 or 5e6 (default: the config's)")->check(CountCheck());
  cmd.add_option("--seed", a.seed, "Seed of everything")->capture_default_str()->check(SeedCheck());
  cmd.add_option("--out", a.out, "Run directory");
  cmd.add_option("--config", a.config, config_help);
  cmd.add_option("--set", a.overrides, "Override a config key: --set max_kl=0.02, --set disc.gp_lambda=5 (repeatable)");
  cmd.add_option("--resume", a.resume, "Continue the run in this directory from its checkpoint");
  cmd.add_option("--init-policy", a.init_policy, init_help);
  cmd.add_option("--threads", a.threads, "LibTorch intra-op threads")->capture_default_str()->check(CLI::Range(1, 1024));
}

void RejectWithResume(const CLI::App& cmd, const RunArgs& args, const std::vector<std::string>& flags) {
  if (args.resume.empty()) return;
  for (const std::string& flag : flags) {
    if (cmd.count(flag) > 0) {
      throw std::invalid_argument("--resume " + args.resume + " continues the run with its own config.yaml; " + flag +
                                  " cannot change it (only --steps, to extend the run, and --threads can be given)");
    }
  }
}

il::RunRequest ToRunRequest(const RunArgs& args) {
  il::RunRequest req;
  req.env = args.env;
  req.seed = args.seed;
  req.out = args.out;
  req.config = args.config;
  req.config_dir = VILD_CONFIG_DIR;
  req.overrides = args.overrides;
  if (!args.steps.empty()) req.overrides.push_back("steps=" + std::to_string(CountOf(args.steps)));
  req.resume = args.resume;
  req.init_policy = InitPolicyArg(args.init_policy, args.resume);
  req.comm = DataParallelWorkers();
  return req;
}

std::string DataParallelLabel(const rl::Collective* comm) {
  if (comm == nullptr) return "";
  return ", data-parallel on " + std::to_string(comm->size()) + " ranks (each collects 1/" +
         std::to_string(comm->size()) + " of every batch)";
}

void EndDataParallel(rl::Collective* comm) {
#ifdef VILD_WITH_MPI
  if (comm != nullptr) exp::FinalizeMpi();
#else
  (void)comm;
#endif
}

rl::Collective* DataParallelWorkers() {
#ifdef VILD_WITH_MPI
  if (!exp::InitMpiIfLaunched()) return nullptr;
  static rl::MpiCollective comm;
  if (comm.size() <= 1) return nullptr;
  static const bool quiet = [] {  // one console: rank 0's (the others' errors still reach stderr)
    if (comm.rank() != 0 && std::freopen("/dev/null", "w", stdout) == nullptr) std::perror("/dev/null");
    return true;
  }();
  (void)quiet;
  return &comm;
#else
  return nullptr;
#endif
}

std::string RuntimeLabel() {
  const std::string core = BlasCore();
  return "BLAS " + (core.empty() ? std::string("not OpenBLAS") : "OpenBLAS " + core) + ", malloc " + Allocator();
}

std::string FormatDuration(double s) {
  char buf[32];
  const int t = static_cast<int>(s);
  std::snprintf(buf, sizeof(buf), "%d:%02d:%02d", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

std::function<void(const rl::ProgressInfo&)> MakeReporter() {
  const bool tty = isatty(fileno(stdout));
  return [tty](const rl::ProgressInfo& p) {
    const double frac = static_cast<double>(p.steps) / static_cast<double>(p.total_steps);
    const double eta = p.fps > 0 ? (p.total_steps - p.steps) / p.fps : 0.0;
    char eval[48] = "";
    if (p.has_eval) std::snprintf(eval, sizeof(eval), "  eval %.1f", p.last_eval_return);
    if (tty) {
      // A run's last batch can end past total_steps (whole episodes, data-parallel shares): the bar stays full.
      const int width = 30, filled = static_cast<int>(std::clamp(frac, 0.0, 1.0) * width);
      std::printf("\r[%s%s] %lld/%lld  %.0f sps  ETA %s%s   ", std::string(filled, '#').c_str(),
                  std::string(width - filled, ' ').c_str(), static_cast<long long>(p.steps),
                  static_cast<long long>(p.total_steps), p.fps, FormatDuration(eta).c_str(), eval);
      if (p.steps >= p.total_steps) std::printf("\n");
    } else {
      std::printf("steps %lld/%lld (%.1f%%)  %.0f sps  elapsed %s  ETA %s%s\n", static_cast<long long>(p.steps),
                  static_cast<long long>(p.total_steps), 100 * frac, p.fps, FormatDuration(p.elapsed_s).c_str(),
                  FormatDuration(eta).c_str(), eval);
    }
    std::fflush(stdout);
  };
}


void FillReplaysWithRandomTransitions(Env& env, uint64_t seed, int steps, const std::vector<rl::Sac*>& sacs) {
  std::vector<double> obs(env.obs_dim()), next(env.obs_dim()), a(env.act_dim()), scaled(env.act_dim());
  env.Reset(Span<double>(obs), seed);
  Rng rng(seed);
  for (int t = 0; t < steps; ++t) {
    for (double& x : a) x = rng.Uniform(-1, 1);
    rl::ScaleAction(env.spec(), a.data(), scaled.data());
    const StepResult r = env.Step(Span<const double>(scaled), Span<double>(next));
    for (rl::Sac* sac : sacs) sac->Observe(obs.data(), a.data(), r.reward, next.data(), r.terminated, r.truncated);
    obs = next;
    if (r.terminated || r.truncated) env.Reset(Span<double>(obs));
  }
}

}  // namespace vild::cli
