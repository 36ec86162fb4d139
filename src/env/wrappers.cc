#include "vild/env/wrappers.h"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace vild {

namespace {

// A 64-bit word inside a double vector, bit for bit (memcpy; never used in arithmetic).
double WordBits(uint64_t w) {
  double d;
  std::memcpy(&d, &w, sizeof(d));
  return d;
}
uint64_t BitsWord(double d) {
  uint64_t w;
  std::memcpy(&w, &d, sizeof(w));
  return w;
}

void AppendRng(const Rng& rng, std::vector<double>& out) {
  for (uint64_t w : rng.state()) out.push_back(WordBits(w));
}
void ReadRng(const std::vector<double>& in, size_t at, Rng& rng) {
  Rng::State s;
  for (size_t i = 0; i < s.size(); ++i) s[i] = BitsWord(in.at(at + i));
  rng.set_state(s);
}

EnvSpec UnitActions(EnvSpec spec) {
  for (int i = 0; i < spec.act_dim(); ++i) {
    const double high = spec.action_space.high[static_cast<size_t>(i)];
    if (!(std::isfinite(high) && high != 0)) {
      throw std::invalid_argument("RescaleAction: " + spec.id + " action_space.high[" + std::to_string(i) +
                                  "] must be finite and non-zero, got " + std::to_string(high));
    }
  }
  spec.action_space = Box::Uniform(spec.act_dim(), -1.0, 1.0);
  return spec;
}

EnvSpec WithContext(EnvSpec spec, int k) {
  if (k < 1) throw std::invalid_argument("EpisodeContext: num_contexts must be >= 1, got " + std::to_string(k));
  for (int i = 0; i < k; ++i) {
    spec.observation_space.low.push_back(0.0);
    spec.observation_space.high.push_back(1.0);
  }
  return spec;
}

}  // namespace

EnvWrapper::EnvWrapper(std::unique_ptr<Env>&& inner, EnvSpec spec) : Env(std::move(spec)), inner_(std::move(inner)) {}

void EnvWrapper::SeedImpl(uint64_t seed) { inner_->Seed(seed); }

void EnvWrapper::ResetImpl(Rng& rng, double* obs) {
  (void)rng;  // the inner env draws from its own stream, seeded through SeedImpl
  inner_->Reset(Span<double>(obs, static_cast<size_t>(inner_->obs_dim())));
}

StepResult EnvWrapper::StepImpl(const double* action, double* obs) {
  return inner_->Step(Span<const double>(action, static_cast<size_t>(inner_->act_dim())),
                      Span<double>(obs, static_cast<size_t>(inner_->obs_dim())));
}

// Layout: [inner physics..., 4 inner RNG words, inner elapsed steps, inner needs_reset, inner physics size, extra...]
std::vector<double> EnvWrapper::GetPhysicsState() const {
  const EnvState s = inner_->GetState();
  std::vector<double> out = s.physics;
  for (uint64_t w : s.rng) out.push_back(WordBits(w));
  out.push_back(static_cast<double>(s.elapsed_steps));
  out.push_back(s.needs_reset ? 1.0 : 0.0);
  out.push_back(static_cast<double>(s.physics.size()));
  for (double x : ExtraState()) out.push_back(x);
  return out;
}

void EnvWrapper::SetPhysicsState(const std::vector<double>& physics) {
  const size_t extra = ExtraState().size();
  if (physics.size() < extra + 7) {
    throw std::invalid_argument(spec().id + ": wrapped env state has " + std::to_string(physics.size()) +
                                " entries, too few for its wrappers");
  }
  const size_t tail = physics.size() - extra;
  const auto n = static_cast<size_t>(physics[tail - 1]);
  if (n + 7 != tail) {
    throw std::invalid_argument(spec().id + ": wrapped env state has " + std::to_string(physics.size()) +
                                " entries, inconsistent with its inner physics size " + std::to_string(n));
  }
  EnvState s;
  s.physics.assign(physics.begin(), physics.begin() + static_cast<std::ptrdiff_t>(n));
  for (size_t i = 0; i < s.rng.size(); ++i) s.rng[i] = BitsWord(physics[n + i]);
  s.elapsed_steps = static_cast<int64_t>(physics[n + 4]);
  s.needs_reset = physics[n + 5] != 0.0;
  inner_->SetState(s);
  SetExtraState(std::vector<double>(physics.begin() + static_cast<std::ptrdiff_t>(tail), physics.end()));
}

RescaleAction::RescaleAction(std::unique_ptr<Env> inner)
    : EnvWrapper(std::move(inner), UnitActions(inner->spec())), scaled_(static_cast<size_t>(act_dim())) {}

StepResult RescaleAction::StepImpl(const double* action, double* obs) {
  const Box& box = inner_->spec().action_space;
  for (size_t i = 0; i < scaled_.size(); ++i) scaled_[i] = action[i] * std::abs(box.high[i]);
  return EnvWrapper::StepImpl(scaled_.data(), obs);
}

ActionNoise::ActionNoise(std::unique_ptr<Env> inner, double stddev)
    : EnvWrapper(std::move(inner), inner->spec()), stddev_(stddev), noisy_(static_cast<size_t>(act_dim())) {
  if (!(stddev >= 0 && std::isfinite(stddev))) {
    throw std::invalid_argument("ActionNoise: stddev must be finite and >= 0, got " + std::to_string(stddev));
  }
}

void ActionNoise::SeedImpl(uint64_t seed) {
  EnvWrapper::SeedImpl(seed);
  noise_.Seed(SeedFor(seed, 0xE7));
}

StepResult ActionNoise::StepImpl(const double* action, double* obs) {
  for (size_t i = 0; i < noisy_.size(); ++i) noisy_[i] = action[i] + stddev_ * noise_.Normal();
  return EnvWrapper::StepImpl(noisy_.data(), obs);
}

std::vector<double> ActionNoise::ExtraState() const {
  std::vector<double> out;
  AppendRng(noise_, out);
  return out;
}

void ActionNoise::SetExtraState(const std::vector<double>& extra) { ReadRng(extra, 0, noise_); }

EpisodeContext::EpisodeContext(std::unique_ptr<Env> inner, int num_contexts)
    : EnvWrapper(std::move(inner), WithContext(inner->spec(), num_contexts)), k_(num_contexts) {}

void EpisodeContext::set_fixed_context(std::optional<int> c) {
  if (c && (*c < 0 || *c >= k_)) {
    throw std::invalid_argument("EpisodeContext: context " + std::to_string(*c) + " is outside [0, " +
                                std::to_string(k_) + ")");
  }
  fixed_ = c;
}

void EpisodeContext::SeedImpl(uint64_t seed) {
  EnvWrapper::SeedImpl(seed);
  draw_.Seed(SeedFor(seed, 0xC7));
}

void EpisodeContext::WriteContext(double* obs) const {
  double* onehot = obs + inner_->obs_dim();
  for (int c = 0; c < k_; ++c) onehot[c] = c == context_ ? 1.0 : 0.0;
}

void EpisodeContext::ResetImpl(Rng& rng, double* obs) {
  EnvWrapper::ResetImpl(rng, obs);
  context_ = fixed_ ? *fixed_ : static_cast<int>(draw_.UniformInt(static_cast<uint64_t>(k_)));
  WriteContext(obs);
}

StepResult EpisodeContext::StepImpl(const double* action, double* obs) {
  const StepResult r = EnvWrapper::StepImpl(action, obs);
  WriteContext(obs);
  return r;
}

std::vector<double> EpisodeContext::ExtraState() const {
  std::vector<double> out;
  AppendRng(draw_, out);
  out.push_back(static_cast<double>(context_));
  out.push_back(fixed_ ? static_cast<double>(*fixed_) : -1.0);
  return out;
}

void EpisodeContext::SetExtraState(const std::vector<double>& extra) {
  ReadRng(extra, 0, draw_);
  context_ = static_cast<int>(extra.at(4));
  const int fixed = static_cast<int>(extra.at(5));
  fixed_ = fixed >= 0 ? std::optional<int>(fixed) : std::nullopt;
}

}  // namespace vild
