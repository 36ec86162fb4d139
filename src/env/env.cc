#include "vild/env/env.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vild {

namespace {

void CheckSize(const EnvSpec& spec, const char* what, size_t got, int want) {
  if (got != static_cast<size_t>(want)) {
    std::ostringstream msg;
    msg << spec.id << ": " << what << " has length " << got << ", expected " << want;
    throw std::invalid_argument(msg.str());
  }
}

}  // namespace

void Env::Reset(Span<double> obs, std::optional<uint64_t> seed) {
  CheckSize(spec_, "observation buffer", obs.size(), obs_dim());
  if (seed) Seed(*seed);
  ResetImpl(rng_, obs.data());
  elapsed_steps_ = 0;
  needs_reset_ = false;
}

std::vector<double> Env::Reset(std::optional<uint64_t> seed) {
  std::vector<double> obs(obs_dim());
  Reset(Span<double>(obs), seed);
  return obs;
}

StepResult Env::Step(Span<const double> action, Span<double> obs) {
  CheckSize(spec_, "action", action.size(), act_dim());
  CheckSize(spec_, "observation buffer", obs.size(), obs_dim());
  for (size_t i = 0; i < action.size(); ++i) {
    if (!std::isfinite(action[i])) {
      std::ostringstream msg;
      msg << spec_.id << ": action[" << i << "] = " << action[i] << " is not finite";
      throw std::invalid_argument(msg.str());
    }
  }
  if (needs_reset_) {
    throw std::logic_error(spec_.id + ": Step called before Reset or after the episode ended");
  }
  StepResult result = StepImpl(action.data(), obs.data());
  ++elapsed_steps_;
  if (!result.terminated && elapsed_steps_ >= spec_.max_episode_steps) result.truncated = true;
  needs_reset_ = result.terminated || result.truncated;
  return result;
}

EnvState Env::GetState() const {
  EnvState s;
  s.physics = GetPhysicsState();
  s.rng = rng_.state();
  s.elapsed_steps = elapsed_steps_;
  s.needs_reset = needs_reset_;
  return s;
}

void Env::SetState(const EnvState& state) {
  SetPhysicsState(state.physics);
  rng_.set_state(state.rng);
  elapsed_steps_ = state.elapsed_steps;
  needs_reset_ = state.needs_reset;
}

}  // namespace vild
