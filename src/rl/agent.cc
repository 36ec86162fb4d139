#include "vild/rl/agent.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "internal.h"
#include "vild/core/files.h"
#include "vild/env/wrappers.h"

namespace vild::rl {

namespace {

// A (1, act_dim) action row into `out` as doubles, in the policy's own [-1, 1] units.
void CopyRow(const torch::Tensor& a, int act_dim, double* out) {
  const torch::Tensor c = a.contiguous();
  for (int i = 0; i < act_dim; ++i) out[i] = c.data_ptr<float>()[i];
}

void ScaleToEnv(const EnvSpec& spec, const float* unit, double* env_action) {
  for (int i = 0; i < spec.act_dim(); ++i) env_action[i] = unit[i] * std::abs(spec.action_space.high[i]);
}

Metrics ToMetrics(const TrpoMetrics& m) {
  return {{"train/surrogate_before", m.surrogate_before}, {"train/surrogate_after", m.surrogate_after},
          {"train/approx_kl", m.kl},                      {"train/entropy_loss", -m.entropy},
          {"train/value_loss", m.value_loss},             {"train/explained_variance", m.explained_variance},
          {"train/step_fraction", m.step_fraction},       {"train/line_search_evals", double(m.line_search_evals)},
          {"train/std", m.std_mean},                      {"train/mean_saturation", m.mean_saturation}};
}

Metrics ToMetrics(const PpoMetrics& m) {
  return {{"train/policy_gradient_loss", m.policy_loss}, {"train/value_loss", m.value_loss},
          {"train/approx_kl", m.approx_kl},             {"train/clip_fraction", m.clip_fraction},
          {"train/entropy_loss", -m.entropy},           {"train/explained_variance", m.explained_variance},
          {"train/n_epochs", double(m.epochs)},         {"train/std", m.std_mean},
          {"train/mean_saturation", m.mean_saturation}};
}

Metrics ToMetrics(const SacMetrics& m) {
  return {{"train/critic_loss", m.critic_loss},     {"train/actor_loss", m.actor_loss},
          {"train/ent_coef", m.ent_coef},           {"train/ent_coef_loss", m.ent_coef_loss},
          {"train/q1_mean", m.q1_mean},             {"train/log_prob_mean", m.log_prob_mean}};
}

// One observation as a (1, obs_dim) float tensor, for greedy actions.
torch::Tensor ObsRow(const double* obs, int obs_dim) {
  torch::Tensor o = torch::empty({1, obs_dim});  // (1, obs_dim)
  float* p = o.data_ptr<float>();
  for (int i = 0; i < obs_dim; ++i) p[i] = static_cast<float>(obs[i]);
  return o;
}

template <typename M>
std::vector<std::string> KeysOf() {
  std::vector<std::string> keys;
  for (const auto& kv : ToMetrics(M{})) keys.push_back(kv.first);
  return keys;
}

// `policy_mean` ("tanh" or "linear") for a Gaussian (TRPO/PPO) policy, empty for SAC's squashed one.
nlohmann::json PolicyMeta(const std::string& algo, const EnvSpec& spec, const std::vector<int64_t>& hidden,
                          const std::string& activation, const std::string& policy_mean) {
  nlohmann::json meta = {{"format", "vild-policy"}, {"version", 1},        {"algo", algo},        {"env", spec.id},
                         {"obs_dim", spec.obs_dim()}, {"act_dim", spec.act_dim()}, {"hidden", hidden},
                         {"activation", activation}};
  if (!policy_mean.empty()) meta["policy_mean"] = policy_mean;
  return meta;
}

// Squashed (SAC's family) or Gaussian (TRPO/PPO): files without a family key are squashed exactly when algo is sac.
bool IsSquashed(const nlohmann::json& meta) {
  return meta.value("family", std::string()) == "squashed" || meta.at("algo").get<std::string>() == "sac";
}

// A Gaussian policy file's mean: files written before the key existed hold a tanh mean.
std::string PolicyMeanOf(const nlohmann::json& meta) { return meta.value("policy_mean", std::string("tanh")); }

// A policy file's meta entry, its dims checked against `spec`.
nlohmann::json ReadPolicyMeta(torch::serialize::InputArchive& archive, const EnvSpec& spec, const std::string& path) {
  c10::IValue meta_value;
  if (!archive.try_read("meta", meta_value) || !meta_value.isString()) {
    c10::IValue counters;  // a run's checkpoint.pt holds the whole trainer, not a policy
    if (archive.try_read("trainer_counters", counters)) {
      throw std::invalid_argument("policy file " + path +
                                  " is a training checkpoint (for --resume), not a policy: use the run's policy.pt or "
                                  "best_model.pt");
    }
    throw std::invalid_argument("policy file " + path + " has no 'meta' entry");
  }
  const nlohmann::json meta = nlohmann::json::parse(meta_value.toStringRef());
  if (meta.value("obs_dim", -1) != spec.obs_dim() || meta.value("act_dim", -1) != spec.act_dim()) {
    throw std::invalid_argument("policy file " + path + " is for " + meta.value("env", std::string("?")) + " (obs " +
                                std::to_string(meta.value("obs_dim", -1)) + ", act " +
                                std::to_string(meta.value("act_dim", -1)) + "), not " + spec.id + " (obs " +
                                std::to_string(spec.obs_dim()) + ", act " + std::to_string(spec.act_dim()) + ")");
  }
  return meta;
}

std::string Join(const std::vector<int64_t>& v) {
  std::string s;
  for (int64_t x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
  return "[" + s + "]";
}

// A policy file's archive; `source` is a file name or a std::istream, as InputArchive::load_from takes them.
template <typename Source>
torch::serialize::InputArchive OpenPolicyArchive(Source& source, const std::string& what) {
  if constexpr (std::is_same_v<Source, const std::string>) {
    if (!std::ifstream(source)) throw std::invalid_argument("policy file " + what + " does not exist or is unreadable");
  }
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(source);
  } catch (const c10::Error& e) {
    throw std::invalid_argument("policy file " + what + " is not a vild policy archive: " + e.what_without_backtrace());
  }
  return archive;
}

// The policy archive of a file for a warm start, checked against the agent's family and architecture (hidden
// sizes, activation and, for a Gaussian policy, its mean: the same weights under another one would be another
// policy).
torch::serialize::InputArchive OpenPolicyForInit(const std::string& path, const EnvSpec& spec, bool squashed,
                                                 const std::vector<int64_t>& hidden, const std::string& activation,
                                                 const std::string& policy_mean) {
  torch::serialize::InputArchive archive = OpenPolicyArchive(path, path);
  const nlohmann::json meta = ReadPolicyMeta(archive, spec, path);
  const std::string algo = meta.at("algo").get<std::string>();
  if (IsSquashed(meta) != squashed) {
    throw std::invalid_argument("init policy " + path + " is a " + algo + " policy (" +
                                (IsSquashed(meta) ? "squashed" : "Gaussian") + "); this agent needs a " +
                                (squashed ? "sac (squashed)" : "trpo or ppo (Gaussian)") + " policy");
  }
  const auto file_hidden = meta.at("hidden").get<std::vector<int64_t>>();
  if (file_hidden != hidden) {
    throw std::invalid_argument("init policy " + path + ": hidden " + Join(file_hidden) + " differs from the config's " +
                                Join(hidden));
  }
  const std::string file_activation = meta.at("activation").get<std::string>();
  if (file_activation != activation) {
    throw std::invalid_argument("init policy " + path + ": activation " + file_activation + " differs from the config's " +
                                activation);
  }
  if (!squashed && PolicyMeanOf(meta) != policy_mean) {
    throw std::invalid_argument("init policy " + path + ": policy_mean " + PolicyMeanOf(meta) +
                                " differs from the config's " + policy_mean);
  }
  torch::serialize::InputArchive policy;
  archive.read("policy", policy);
  return policy;
}

// TRPO and PPO: collect one batch, apply the reward hook, update.
template <typename Algo, typename Config>
class OnPolicyAgent final : public Agent {
 public:
  OnPolicyAgent(std::string algo, std::unique_ptr<Env> env, const Config& config, uint64_t seed)
      : algo_(std::move(algo)), env_(std::move(env)), impl_(env_->spec(), config, seed), collector_(*env_, seed) {}

  const std::string& algo() const override { return algo_; }

  void set_collective(Collective* comm) override {
    if constexpr (std::is_same_v<Algo, Trpo> || std::is_same_v<Algo, Ppo>) {
      impl_.set_collective(comm);
      workers_ = comm != nullptr ? comm->size() : 1;
    } else {
      Agent::set_collective(comm);
    }
  }

  Collected Collect() override {
    const int64_t min_steps = (impl_.config().min_batch_steps + workers_ - 1) / workers_;  // this worker's share
    batch_ = collector_.Collect(*impl_.policy(), min_steps, impl_.generator());
    Collected c;
    c.steps = batch_.size();
    c.episode_returns = std::move(batch_.episode_returns);
    c.episode_lengths = std::move(batch_.episode_lengths);
    c.experience = Experience{batch_.obs, batch_.actions, batch_.next_obs, batch_.rewards, /*replay=*/false};
    return c;
  }

  Metrics Learn(const Experience& experience) override {
    if (experience.rewards.numel() != batch_.size()) {
      throw std::invalid_argument(algo_ + ": " + std::to_string(experience.rewards.numel()) + " rewards for a batch of " +
                                  std::to_string(batch_.size()));
    }
    batch_.rewards = experience.rewards.detach().reshape({-1}).to(torch::kFloat32);
    return ToMetrics(impl_.Update(batch_));
  }

  torch::Tensor LogProb(const torch::Tensor& obs, const torch::Tensor& actions) const override {
    torch::NoGradGuard no_grad;
    return const_cast<Algo&>(impl_).policy()->forward(obs).LogProb(actions);  // (B)
  }

  std::vector<std::string> MetricKeys() const override {
    return KeysOf<decltype(std::declval<Algo&>().Update(std::declval<const OnPolicyBatch&>()))>();
  }

  void ActGreedy(const double* obs, double* env_action) override {
    torch::NoGradGuard no_grad;
    const torch::Tensor a = impl_.policy()->forward(ObsRow(obs, env_->obs_dim())).mean.contiguous();  // (1, act_dim)
    ScaleToEnv(env_->spec(), a.data_ptr<float>(), env_action);
  }

  double entropy_coef() const override { return impl_.config().entropy_coef; }

  void Save(torch::serialize::OutputArchive& archive) const override {
    torch::serialize::OutputArchive algo;
    impl_.Save(algo);
    archive.write("algorithm", algo);
    WriteEnvState(archive, "train_env", env_->GetState());
    collector_.Save(archive);
  }

  void Load(torch::serialize::InputArchive& archive) override {
    torch::serialize::InputArchive algo;
    archive.read("algorithm", algo);
    impl_.Load(algo);
    env_->SetState(ReadEnvState(archive, "train_env"));
    collector_.Load(archive);
  }

  void SavePolicy(torch::serialize::OutputArchive& archive) const override {
    const auto& c = impl_.config();
    archive.write("meta", c10::IValue(PolicyMeta(algo_, env_->spec(), c.hidden, c.activation, c.policy_mean).dump()));
    torch::serialize::OutputArchive policy;
    impl_.policy()->save(policy);
    archive.write("policy", policy);
  }

  void InitPolicy(const std::string& path) override {
    const auto& c = impl_.config();
    torch::serialize::InputArchive policy =
        OpenPolicyForInit(path, env_->spec(), false, c.hidden, c.activation, c.policy_mean);
    impl_.policy()->load(policy);
    impl_.policy()->ProjectLogStd();  // a warm start below this run's log-std floor starts at the floor
  }

 private:
  std::string algo_;
  std::unique_ptr<Env> env_;
  Algo impl_;
  OnPolicyCollector collector_;
  OnPolicyBatch batch_;  // the last Collect's
  int64_t workers_ = 1;  // data-parallel workers sharing each batch
};

// SAC: one env step per iteration, one update per step after the warm-up.
class SacAgent final : public Agent {
 public:
  SacAgent(std::unique_ptr<Env> env, const SacConfig& config, uint64_t seed)
      : env_(std::move(env)), sac_(env_->spec(), config, seed), obs_(env_->obs_dim()), next_obs_(env_->obs_dim()),
        action_(env_->act_dim()), env_action_(env_->act_dim()) {
    env_->Reset(Span<double>(obs_), seed);
  }

  const std::string& algo() const override { return algo_; }

  Collected Collect() override {
    Collected c;
    sac_.Act(obs_.data(), /*deterministic=*/false, action_.data());
    for (int i = 0; i < env_->act_dim(); ++i) env_action_[i] = action_[i] * std::abs(env_->spec().action_space.high[i]);
    const StepResult s = env_->Step(Span<const double>(env_action_), Span<double>(next_obs_));
    ++total_steps_;
    c.steps = 1;
    sac_.Observe(obs_.data(), action_.data(), s.reward, next_obs_.data(), s.terminated, s.truncated);
    episode_return_ += s.reward;
    if (s.terminated || s.truncated) {
      c.episode_returns.push_back(episode_return_);
      c.episode_lengths.push_back(env_->elapsed_steps());
      episode_return_ = 0.0;
      env_->Reset(Span<double>(obs_));
    } else {
      obs_.swap(next_obs_);
    }
    if (sac_.UpdateDue(total_steps_)) {
      batch_ = sac_.SampleBatch();
      c.experience = Experience{batch_.obs, batch_.action, batch_.next_obs, batch_.reward, /*replay=*/true};
    }
    return c;
  }

  Metrics Learn(const Experience& experience) override {
    if (experience.rewards.numel() != batch_.size()) {
      throw std::invalid_argument("sac: " + std::to_string(experience.rewards.numel()) + " rewards for a batch of " +
                                  std::to_string(batch_.size()));
    }
    batch_.reward = experience.rewards.detach().reshape({batch_.size()}).to(torch::kFloat32);
    return ToMetrics(sac_.Update(batch_));
  }

  // The exact density of a squashed action a = tanh(x): log N(atanh a; mean, std) - sum log(1 - a^2), with a
  // clamped into (-1, 1) (a demonstration's u may lie outside). The reference's AIRL-with-SAC treats a as the
  // pre-tanh x instead (vild_method.md §4.9); we do not reproduce that quirk (docs/baselines.md).
  torch::Tensor LogProb(const torch::Tensor& obs, const torch::Tensor& actions) const override {
    torch::NoGradGuard no_grad;
    const torch::Tensor a = actions.clamp(-1.0 + 1e-6, 1.0 - 1e-6);  // (B, act_dim)
    const nn::DiagGaussian g = const_cast<Sac&>(sac_).policy()->forward(obs);
    return g.LogProb(torch::atanh(a)) - torch::log(1 - a.pow(2) + 1e-6).sum(1);  // (B)
  }

  std::vector<std::string> MetricKeys() const override { return KeysOf<SacMetrics>(); }

  void ActGreedy(const double* obs, double* env_action) override {
    std::vector<double> a = sac_.Act(obs, /*deterministic=*/true);
    for (int i = 0; i < env_->act_dim(); ++i) env_action[i] = a[i] * std::abs(env_->spec().action_space.high[i]);
  }

  double entropy_coef() const override { return sac_.alpha(); }

  void Save(torch::serialize::OutputArchive& archive) const override {
    torch::serialize::OutputArchive algo;
    sac_.Save(algo);
    archive.write("algorithm", algo);
    WriteEnvState(archive, "train_env", env_->GetState());
    archive.write("agent_obs", torch::tensor(obs_, torch::kFloat64));
    archive.write("agent_episode_return", torch::tensor(episode_return_, torch::kFloat64));
    archive.write("agent_total_steps", torch::tensor(total_steps_, torch::kInt64));
  }

  void Load(torch::serialize::InputArchive& archive) override {
    torch::serialize::InputArchive algo;
    archive.read("algorithm", algo);
    sac_.Load(algo);
    env_->SetState(ReadEnvState(archive, "train_env"));
    torch::Tensor obs, ret, steps;
    archive.read("agent_obs", obs);
    archive.read("agent_episode_return", ret);
    archive.read("agent_total_steps", steps);
    std::copy(obs.data_ptr<double>(), obs.data_ptr<double>() + obs_.size(), obs_.begin());
    episode_return_ = ret.item<double>();
    total_steps_ = steps.item<int64_t>();
  }

  void SavePolicy(torch::serialize::OutputArchive& archive) const override {
    const auto& c = sac_.config();
    WriteSquashedPolicy(archive, algo_, env_->spec(), c.hidden, c.activation, *sac_.policy());
  }

  void InitPolicy(const std::string& path) override {
    const auto& c = sac_.config();
    torch::serialize::InputArchive policy = OpenPolicyForInit(path, env_->spec(), true, c.hidden, c.activation, "");
    sac_.InitPolicy(policy);
  }

 private:
  std::string algo_ = "sac";
  std::unique_ptr<Env> env_;
  Sac sac_;
  std::vector<double> obs_, next_obs_, action_, env_action_;
  double episode_return_ = 0.0;
  int64_t total_steps_ = 0;
  ReplayBatch batch_;  // the last Collect's mini-batch
};

class GaussianRunner final : public PolicyRunner {
 public:
  GaussianRunner(nn::GaussianPolicy policy, EnvSpec spec) : policy_(std::move(policy)), spec_(std::move(spec)) {}
  void ActGreedy(const double* obs, double* env_action) override {
    torch::NoGradGuard no_grad;
    const torch::Tensor a = policy_->forward(ObsRow(obs, spec_.obs_dim())).mean.contiguous();
    ScaleToEnv(spec_, a.data_ptr<float>(), env_action);
  }
  void Act(const double* obs, bool deterministic, at::Generator& gen, double* unit_action) override {
    torch::NoGradGuard no_grad;
    CopyRow(policy_->Act(ObsRow(obs, spec_.obs_dim()), deterministic, gen), spec_.act_dim(), unit_action);
  }

 private:
  nn::GaussianPolicy policy_;
  EnvSpec spec_;
};

class SquashedRunner final : public PolicyRunner {
 public:
  SquashedRunner(nn::SquashedGaussianPolicy policy, EnvSpec spec) : policy_(std::move(policy)), spec_(std::move(spec)) {}
  void ActGreedy(const double* obs, double* env_action) override {
    torch::NoGradGuard no_grad;
    const torch::Tensor a = policy_->Greedy(ObsRow(obs, spec_.obs_dim())).contiguous();
    ScaleToEnv(spec_, a.data_ptr<float>(), env_action);
  }
  void Act(const double* obs, bool deterministic, at::Generator& gen, double* unit_action) override {
    torch::NoGradGuard no_grad;
    const torch::Tensor o = ObsRow(obs, spec_.obs_dim());
    CopyRow(deterministic ? policy_->Greedy(o) : policy_->Sample(o, gen).action, spec_.act_dim(), unit_action);
  }

 private:
  nn::SquashedGaussianPolicy policy_;
  EnvSpec spec_;
};

}  // namespace

void Agent::set_collective(Collective* comm) {
  if (comm == nullptr || comm->size() <= 1) return;
  throw std::invalid_argument(algo() + " has no data-parallel update (trpo and ppo have): run it on one rank, or spread "
                              "its seeds over the ranks with `mpirun vild sweep`");
}

std::unique_ptr<Agent> MakeAgent(const std::string& algo, std::unique_ptr<Env> env, const AgentConfigs& configs,
                                 uint64_t seed) {
  if (algo == "trpo") return std::make_unique<OnPolicyAgent<Trpo, TrpoConfig>>("trpo", std::move(env), configs.trpo, seed);
  if (algo == "ppo") return std::make_unique<OnPolicyAgent<Ppo, PpoConfig>>("ppo", std::move(env), configs.ppo, seed);
  if (algo == "sac") return std::make_unique<SacAgent>(std::move(env), configs.sac, seed);
  throw std::invalid_argument("unknown algo '" + algo + "'; expected trpo, ppo or sac");
}

void WriteSquashedPolicy(torch::serialize::OutputArchive& archive, const std::string& algo, const EnvSpec& spec,
                         const std::vector<int64_t>& hidden, const std::string& activation,
                         const nn::SquashedGaussianPolicyImpl& policy) {
  nlohmann::json meta = PolicyMeta(algo, spec, hidden, activation, "");
  if (algo != "sac") meta["family"] = "squashed";  // SAC's own files stay as they were
  archive.write("meta", c10::IValue(meta.dump()));
  torch::serialize::OutputArchive p;
  policy.save(p);
  archive.write("policy", p);
}

IterationResult Agent::Iterate() {
  Collected c = Collect();
  IterationResult r;
  r.steps = c.steps;
  if (c.experience) r.metrics = Learn(*c.experience);
  r.episode_returns = std::move(c.episode_returns);
  r.episode_lengths = std::move(c.episode_lengths);
  return r;
}

void SavePolicyFile(const Agent& agent, const std::string& path) { WriteTextAtomically(path, SerializePolicy(agent)); }

std::string SerializePolicy(const Agent& agent) {
  torch::serialize::OutputArchive archive;
  agent.SavePolicy(archive);
  std::ostringstream out(std::ios::binary);
  archive.save_to(out);
  return out.str();
}

namespace {

std::unique_ptr<PolicyRunner> RunnerFromArchive(torch::serialize::InputArchive& archive, const EnvSpec& spec,
                                                const std::string& path) {
  const nlohmann::json meta = ReadPolicyMeta(archive, spec, path);
  nn::PolicyOptions o{spec.obs_dim(), spec.act_dim(), meta.at("hidden").get<std::vector<int64_t>>(),
                      nn::ParseActivation(meta.at("activation").get<std::string>()), 0.0};
  o.tanh_mean = nn::ParsePolicyMean(PolicyMeanOf(meta));
  torch::serialize::InputArchive policy;
  archive.read("policy", policy);
  if (IsSquashed(meta)) {
    nn::SquashedGaussianPolicy p(o);
    p->load(policy);
    return std::make_unique<SquashedRunner>(p, spec);
  }
  nn::GaussianPolicy p(o);
  p->load(policy);
  return std::make_unique<GaussianRunner>(p, spec);
}

// `source` is a file name or a std::istream, as InputArchive::load_from takes them.
template <typename Source>
std::unique_ptr<PolicyRunner> LoadRunner(Source& source, const EnvSpec& spec, const std::string& what) {
  torch::serialize::InputArchive archive = OpenPolicyArchive(source, what);
  return RunnerFromArchive(archive, spec, what);
}

}  // namespace

std::unique_ptr<PolicyRunner> LoadPolicyFile(const std::string& path, const EnvSpec& spec) {
  return LoadRunner(path, spec, path);
}

std::unique_ptr<PolicyRunner> PolicyFromBytes(const std::string& bytes, const EnvSpec& spec, const std::string& what) {
  std::istringstream in(bytes, std::ios::binary);
  return LoadRunner(in, spec, what);
}

void WriteEnvState(torch::serialize::OutputArchive& archive, const std::string& key, const EnvState& state) {
  archive.write(key + "_physics", torch::tensor(state.physics, torch::kFloat64));
  std::vector<int64_t> words;
  for (uint64_t w : state.rng) words.push_back(static_cast<int64_t>(w));
  words.push_back(state.elapsed_steps);
  words.push_back(state.needs_reset ? 1 : 0);
  archive.write(key + "_counters", torch::tensor(words, torch::kInt64));
}

EnvState ReadEnvState(torch::serialize::InputArchive& archive, const std::string& key) {
  torch::Tensor physics, counters;
  archive.read(key + "_physics", physics);
  archive.read(key + "_counters", counters);
  EnvState s;
  s.physics.assign(physics.data_ptr<double>(), physics.data_ptr<double>() + physics.numel());
  const int64_t* c = counters.data_ptr<int64_t>();
  for (size_t i = 0; i < s.rng.size(); ++i) s.rng[i] = static_cast<uint64_t>(c[i]);
  s.elapsed_steps = c[s.rng.size()];
  s.needs_reset = c[s.rng.size() + 1] != 0;
  return s;
}

EvalResult EvaluateGreedy(const std::function<void(const double*, double*)>& act, Env& env, int episodes) {
  EvalResult r;
  std::vector<double> obs(env.obs_dim()), action(env.act_dim());
  double length_sum = 0.0;
  for (int e = 0; e < episodes; ++e) {
    env.Reset(Span<double>(obs));
    double ret = 0.0;
    StepResult s;
    do {
      act(obs.data(), action.data());
      s = env.Step(Span<const double>(action), Span<double>(obs));
      ret += s.reward;
    } while (!s.terminated && !s.truncated);
    r.returns.push_back(ret);
    r.lengths.push_back(env.elapsed_steps());
    r.truncated.push_back(!s.terminated);
    length_sum += static_cast<double>(env.elapsed_steps());
  }
  double mean = 0.0;
  for (double x : r.returns) mean += x;
  mean /= episodes;
  double var = 0.0;
  for (double x : r.returns) var += (x - mean) * (x - mean);
  r.mean_return = mean;
  r.std_error = std::sqrt(var / episodes) / std::sqrt(static_cast<double>(episodes));
  r.mean_length = length_sum / episodes;
  return r;
}

EvalResult EvaluatePerContext(const std::function<void(const double*, double*)>& act, Env& env, int episodes) {
  auto* context = FindWrapper<EpisodeContext>(env);
  if (context == nullptr) throw std::invalid_argument("EvaluatePerContext: " + env.spec().id + " has no EpisodeContext");
  EvalResult all;
  double length_sum = 0.0;
  for (int c = 0; c < context->num_contexts(); ++c) {
    context->set_fixed_context(c);
    const EvalResult r = EvaluateGreedy(act, env, episodes);
    all.context_means.push_back(r.mean_return);
    all.returns.insert(all.returns.end(), r.returns.begin(), r.returns.end());
    all.lengths.insert(all.lengths.end(), r.lengths.begin(), r.lengths.end());
    all.truncated.insert(all.truncated.end(), r.truncated.begin(), r.truncated.end());
    length_sum += r.mean_length;
  }
  context->set_fixed_context(std::nullopt);
  const auto k = static_cast<double>(all.context_means.size());
  double mean = 0.0, var = 0.0;
  for (double x : all.context_means) mean += x / k;
  for (double x : all.context_means) var += (x - mean) * (x - mean) / k;
  all.mean_return = mean;
  all.std_error = std::sqrt(var) / std::sqrt(k);
  all.mean_length = length_sum / k;
  return all;
}

}  // namespace vild::rl
