#include "vild/data/generator.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "vild/envs/box2d/lunar_lander.h"

namespace vild::data {

namespace {

std::string LevelName(const std::string& noise, double level) {
  std::ostringstream s;
  s.precision(2);
  s << std::fixed << noise << "_" << level;
  return s.str();
}

}  // namespace

void LunarLanderHeuristicExpert::Act(const double* obs, double* unit_action) {
  const auto a = LunarLanderHeuristic(obs);
  unit_action[0] = a[0];
  unit_action[1] = a[1];
}

void GeneratorConfig::Validate() const {
  ParseNoiseType(noise);
  if (levels.empty()) throw std::invalid_argument("generate: levels must not be empty");
  for (double l : levels) {
    if (!(l >= 0.0) || !std::isfinite(l)) {
      throw std::invalid_argument("generate: noise level " + std::to_string(l) + " must be finite and >= 0");
    }
  }
  if (min_pairs < 1) throw std::invalid_argument("generate: min_pairs must be >= 1, got " + std::to_string(min_pairs));
}

Dataset GenerateDemonstrations(const GeneratorConfig& config, Expert& expert, Env& env,
                               std::vector<GeneratedDemonstrator>* summary) {
  config.Validate();
  const NoiseType type = ParseNoiseType(config.noise);
  const EnvSpec& spec = env.spec();
  if (type == NoiseType::kPdGain && spec.id.rfind("LunarLander", 0) != 0) {
    throw std::invalid_argument("generate: pd-gain noise perturbs the LunarLander heuristic; env is " + spec.id);
  }
  const int64_t ds = spec.obs_dim(), da = spec.act_dim();
  Dataset d;
  d.meta.env_id = spec.id;
  d.meta.obs_dim = ds;
  d.meta.act_dim = da;
  d.meta.source = config.source.empty() ? "vild data generate (" + expert.name() + ")" : config.source;
  d.meta.generator_version = kGeneratorVersion;
  d.meta.seed = config.seed;
  if (summary != nullptr) summary->clear();

  std::vector<double> obs(static_cast<size_t>(ds)), next(static_cast<size_t>(ds));
  std::vector<double> a(static_cast<size_t>(da)), u(static_cast<size_t>(da)), env_action(static_cast<size_t>(da));
  int32_t episode = 0;
  for (size_t k = 0; k < config.levels.size(); ++k) {
    const double level = config.levels[k];
    // Every level starts from the same random streams (the reference reseeds env and RNGs per level).
    Rng noise_rng(SeedFor(config.seed, 1));
    expert.Seed(SeedFor(config.seed, 2));
    std::unique_ptr<ActionNoise> action_noise;
    if (type == NoiseType::kGaussian) action_noise = std::make_unique<GaussianActionNoise>(da, level);
    if (type == NoiseType::kTsd) action_noise = std::make_unique<TsdActionNoise>(da, level);
    PdGainNoise gain_noise(level);
    env.Reset(Span<double>(obs), config.seed);
    std::vector<double> returns;
    int64_t pairs = 0;
    bool first_episode = true;
    while (pairs < config.min_pairs) {
      if (!first_episode) env.Reset(Span<double>(obs));
      first_episode = false;
      if (action_noise) action_noise->Reset();
      gain_noise.Reset();
      double ret = 0.0;
      for (int32_t t = 0;; ++t) {
        if (type == NoiseType::kPdGain) {
          // Only the angle controller's gains are perturbed; the action is clipped and stored as executed.
          LunarLanderHeuristicGains g;
          if (level > 0) {
            const PdGainNoise::Gains n = gain_noise.Sample(noise_rng);
            g.angle_p = n.angle_p;
            g.angle_d = n.angle_d;
          }
          const auto h = LunarLanderHeuristic(obs.data(), g);
          for (int64_t i = 0; i < da; ++i) u[static_cast<size_t>(i)] = std::clamp(h[static_cast<size_t>(i)], -1.0, 1.0);
        } else {
          expert.Act(obs.data(), a.data());
          if (level > 0) {
            action_noise->Apply(a.data(), u.data(), noise_rng);
          } else {
            u = a;
          }
        }
        for (int64_t i = 0; i < da; ++i) {
          const auto ii = static_cast<size_t>(i);
          env_action[ii] = std::clamp(u[ii], -1.0, 1.0) * std::abs(spec.action_space.high[ii]);
        }
        const StepResult r = env.Step(Span<const double>(env_action), Span<double>(next));
        for (double x : obs) d.observations.push_back(static_cast<float>(x));
        for (double x : u) d.actions.push_back(static_cast<float>(x));  // unclipped, as the reference stores it
        for (double x : next) d.next_observations.push_back(static_cast<float>(x));
        d.demonstrator.push_back(static_cast<int32_t>(k));
        d.episode.push_back(episode);
        d.step.push_back(t);
        d.terminated.push_back(r.terminated ? 1 : 0);
        d.truncated.push_back(r.truncated && !r.terminated ? 1 : 0);
        d.rewards.push_back(r.reward);
        ret += r.reward;
        ++pairs;
        if (r.terminated || r.truncated) break;
        obs.swap(next);
      }
      returns.push_back(ret);
      ++episode;
    }
    double mean = 0.0, var = 0.0;
    for (double x : returns) mean += x;
    mean /= static_cast<double>(returns.size());
    for (double x : returns) var += (x - mean) * (x - mean);
    var /= static_cast<double>(returns.size());
    DemonstratorInfo info;
    info.name = LevelName(config.noise, level);
    info.noise_type = config.noise;
    info.noise_level = level;
    info.true_mean_return = mean;
    d.demonstrators.push_back(info);
    if (summary != nullptr) {
      summary->push_back({level, pairs, static_cast<int64_t>(returns.size()), mean, std::sqrt(var)});
    }
  }
  d.Validate(d.meta.source);
  return d;
}

}  // namespace vild::data
