// The C++ side of tests/test_envs.py's bit-exactness check: steps env ID from seed S for T steps with the actions
// a_t[i] = high[i] * sin(0.1 t + i) (the Python test computes the same), printing each step's reward, flags and
// observation as hexadecimal floats, so that Python can compare bit for bit. Resets (with no seed) when an
// episode ends. Usage: vild_env_trace ID SEED STEPS
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "vild/env/registry.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: vild_env_trace ID SEED STEPS\n");
    return 2;
  }
  auto env = vild::MakeEnv(argv[1]);
  const int steps = std::atoi(argv[3]);
  std::vector<double> obs(static_cast<size_t>(env->obs_dim())), act(static_cast<size_t>(env->act_dim()));
  env->Reset(vild::Span<double>(obs), std::strtoull(argv[2], nullptr, 10));
  std::printf("reset");
  for (double v : obs) std::printf(" %a", v);
  std::printf("\n");
  for (int t = 0; t < steps; ++t) {
    for (size_t i = 0; i < act.size(); ++i) act[i] = env->spec().action_space.high[i] * std::sin(0.1 * t + static_cast<double>(i));
    const vild::StepResult r = env->Step(vild::Span<const double>(act), vild::Span<double>(obs));
    std::printf("%a %d %d", r.reward, r.terminated ? 1 : 0, r.truncated ? 1 : 0);
    for (double v : obs) std::printf(" %a", v);
    std::printf("\n");
    if (r.terminated || r.truncated) {
      env->Reset(vild::Span<double>(obs));
      std::printf("reset");
      for (double v : obs) std::printf(" %a", v);
      std::printf("\n");
    }
  }
  return 0;
}
