#include "vild/config/rl_config.h"
#include "vild/core/yaml_file.h"

#include "vild/config/fields.h"
#include "vild/envs/mujoco/physics_options.h"
#include "vild/il/method.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace vild::config {

namespace {

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

}  // namespace

Field Bind(const std::string& name, double& v) {
  return {name,
          [&v, name](const std::string& t) {
            size_t used = 0;
            double x = 0;
            try {
              x = std::stod(t, &used);
            } catch (const std::exception&) {
              used = 0;
            }
            if (used != t.size() || t.empty()) throw std::invalid_argument(name + ": '" + t + "' is not a number");
            v = x;
          },
          [&v] {
            std::ostringstream s;
            s.precision(12);
            s << v;
            return s.str();
          }};
}

template <typename Int>
Field BindIntT(const std::string& name, Int& v) {
  return {name,
          [&v, name](const std::string& t) {
            // Plain integers exactly; integers written as floats (1e6), as YAML users do; no fractions.
            char* end = nullptr;
            errno = 0;
            long long x = t.empty() ? 0 : std::strtoll(t.c_str(), &end, 10);
            bool whole = !t.empty() && end == t.c_str() + t.size();
            if (whole && errno == ERANGE) {
              throw std::invalid_argument(name + ": " + t + " is out of range (a 64-bit integer)");
            }
            if (!whole) {
              errno = 0;
              const double d = t.empty() ? 0.0 : std::strtod(t.c_str(), &end);
              if (t.empty() || end != t.c_str() + t.size() || !std::isfinite(d) || d != std::floor(d)) {
                throw std::invalid_argument(name + ": '" + t + "' is not an integer");
              }
              if (std::fabs(d) >= 9.2e18) throw std::invalid_argument(name + ": " + t + " is out of range (a 64-bit integer)");
              x = static_cast<long long>(d);
            }
            using Limits = std::numeric_limits<Int>;
            if (x < static_cast<long long>(Limits::min()) || x > static_cast<long long>(Limits::max())) {
              throw std::invalid_argument(name + ": " + t + " is out of range (at most " + std::to_string(Limits::max()) +
                                          ")");
            }
            v = static_cast<Int>(x);
          },
          [&v] { return std::to_string(v); }};
}

Field BindInt(const std::string& name, int64_t& v) { return BindIntT(name, v); }
Field BindInt(const std::string& name, int& v) { return BindIntT(name, v); }

Field Bind(const std::string& name, bool& v) {
  return {name,
          [&v, name](const std::string& t) {
            if (t == "true" || t == "1") {
              v = true;
            } else if (t == "false" || t == "0") {
              v = false;
            } else {
              throw std::invalid_argument(name + ": '" + t + "' is not a boolean (true/false)");
            }
          },
          [&v] { return std::string(v ? "true" : "false"); }};
}

Field Bind(const std::string& name, std::string& v) {
  return {name, [&v](const std::string& t) { v = t; }, [&v] { return v; }};
}

Field Bind(const std::string& name, std::vector<int64_t>& v) {
  return {name,
          [&v, name](const std::string& t) {
            std::string s = t;
            if (!s.empty() && s.front() == '[') s = s.substr(1);
            if (!s.empty() && s.back() == ']') s.pop_back();
            std::vector<int64_t> out;
            std::stringstream ss(s);
            std::string item;
            while (std::getline(ss, item, ',')) {
              item = Trim(item);
              size_t used = 0;
              long long x = 0;
              try {
                x = std::stoll(item, &used);
              } catch (const std::exception&) {
                used = 0;
              }
              if (item.empty() || used != item.size() || x <= 0) {
                throw std::invalid_argument(name + ": '" + t + "' is not a list of positive integers like [100, 100]");
              }
              out.push_back(x);
            }
            v = out;
          },
          [&v] {
            std::string s = "[";
            for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
            return s + "]";
          }};
}

namespace {

std::vector<Field> AlgoFields(RlRunConfig& c) {
  if (c.algo == "trpo") {
    rl::TrpoConfig& t = c.agent.trpo;
    return {Bind("gamma", t.gamma), Bind("gae_lambda", t.gae_lambda), BindInt("min_batch_steps", t.min_batch_steps),
            Bind("max_kl", t.max_kl), Bind("damping", t.damping), BindInt("cg_iterations", t.cg_iterations),
            Bind("cg_residual_tol", t.cg_residual_tol), BindInt("line_search_steps", t.line_search_steps),
            Bind("accept_ratio", t.accept_ratio), Bind("max_kl_ratio", t.max_kl_ratio),
            Bind("entropy_coef", t.entropy_coef), Bind("value_lr", t.value_lr), BindInt("value_epochs", t.value_epochs),
            BindInt("value_batch", t.value_batch), Bind("hidden", t.hidden), Bind("activation", t.activation),
            Bind("log_std_init", t.log_std_init), Bind("log_std_min", t.log_std_min),
            Bind("policy_mean", t.policy_mean), Bind("timeout_as_terminal", t.timeout_as_terminal),
            Bind("fisher", t.fisher), BindInt("update_threads", t.update_threads)};
  }
  if (c.algo == "ppo") {
    rl::PpoConfig& p = c.agent.ppo;
    return {Bind("gamma", p.gamma), Bind("gae_lambda", p.gae_lambda), BindInt("min_batch_steps", p.min_batch_steps),
            Bind("clip", p.clip), BindInt("max_epochs", p.max_epochs), Bind("target_kl", p.target_kl),
            Bind("kl_stop", p.kl_stop), Bind("entropy_coef", p.entropy_coef), Bind("policy_lr", p.policy_lr),
            Bind("value_lr", p.value_lr),
            Bind("hidden", p.hidden), Bind("activation", p.activation), Bind("log_std_init", p.log_std_init),
            Bind("log_std_min", p.log_std_min), Bind("policy_mean", p.policy_mean),
            Bind("timeout_as_terminal", p.timeout_as_terminal),
            BindInt("update_threads", p.update_threads)};
  }
  if (c.algo == "sac") {
    rl::SacConfig& s = c.agent.sac;
    return {Bind("gamma", s.gamma), Bind("tau", s.tau), BindInt("batch_size", s.batch_size),
            BindInt("replay_capacity", s.replay_capacity), BindInt("update_after", s.update_after),
            BindInt("random_steps", s.random_steps), Bind("actor_lr", s.actor_lr), Bind("critic_lr", s.critic_lr),
            Bind("alpha_lr", s.alpha_lr), Bind("init_log_alpha", s.init_log_alpha),
            Bind("target_entropy_scale", s.target_entropy_scale), Bind("policy_l2", s.policy_l2),
            Bind("antithetic", s.antithetic), Bind("timeout_as_terminal", s.timeout_as_terminal),
            Bind("hidden", s.hidden), Bind("activation", s.activation), BindInt("update_threads", s.update_threads)};
  }
  throw std::invalid_argument("unknown algo '" + c.algo + "'; expected trpo, ppo or sac");
}

std::vector<Field> DiscFields(RlRunConfig& c) {
  il::DiscriminatorConfig& d = c.disc;
  std::vector<Field> f = {Bind("loss", d.loss), Bind("negative_reward", d.negative_reward),
                          Bind("reward_bound", d.reward_bound), Bind("gp_lambda", d.gp_lambda),
                          Bind("gp_center", d.gp_center), Bind("hidden", d.hidden), Bind("activation", d.activation),
                          Bind("lr", d.lr), BindInt("batch_size", d.batch_size), BindInt("updates", d.updates),
                          BindInt("update_threads", d.update_threads)};
  for (Field& x : f) x.name = "disc." + x.name;
  return f;
}

std::vector<Field> VildFields(RlRunConfig& c) {
  il::VildConfig& v = c.vild;
  std::vector<Field> f = {Bind("noise_lr", v.noise_lr), Bind("posterior_lr", v.posterior_lr),
                          BindInt("q_steps", v.q_steps), BindInt("q_steps_late", v.q_steps_late),
                          Bind("q_late_fraction", v.q_late_fraction), BindInt("bc_steps", v.bc_steps),
                          Bind("noise_model", v.noise_model), Bind("log_c_init", v.log_c_init),
                          Bind("execution_noise", v.execution_noise),
                          Bind("importance_sampling", v.importance_sampling), Bind("is_proposal", v.is_proposal),
                          Bind("is_draw", v.is_draw), Bind("psi_coef", v.psi_coef), Bind("psi_l2", v.psi_l2),
                          Bind("posterior_std", v.posterior_std), Bind("split_by_episode", v.split_by_episode),
                          Bind("demo_pairing", v.demo_pairing)};
  for (Field& x : f) x.name = "vild." + x.name;
  return f;
}

// Keys VILD had before the discriminator's were shared: vild.<old> now sets disc.<new>.
std::string SharedKeyAlias(const std::string& name) {
  static const std::vector<std::pair<std::string, std::string>> kAliases = {
      {"vild.loss", "disc.loss"},         {"vild.negative_reward", "disc.negative_reward"},
      {"vild.reward_bound", "disc.reward_bound"}, {"vild.gp_lambda", "disc.gp_lambda"},
      {"vild.gp_center", "disc.gp_center"}, {"vild.hidden", "disc.hidden"},
      {"vild.activation", "disc.activation"}, {"vild.reward_lr", "disc.lr"},
      {"vild.batch_size", "disc.batch_size"}, {"vild.reward_updates", "disc.updates"},
      {"vild.update_threads", "disc.update_threads"}};
  for (const auto& [from, to] : kAliases) {
    if (name == from) return to;
  }
  return name;
}

std::vector<Field> AllFields(RlRunConfig& c) {
  std::vector<Field> f = {BindInt("steps", c.trainer.total_steps), BindInt("eval_every", c.trainer.eval_every),
                          BindInt("eval_episodes", c.trainer.eval_episodes),
                          BindInt("checkpoint_every", c.trainer.checkpoint_every),
                          Bind("eval_async", c.trainer.eval_async), Bind("tensorboard", c.trainer.tensorboard),
                          Bind("inertia", c.inertia), Bind("physics", c.physics)};
  for (Field& a : AlgoFields(c)) f.push_back(std::move(a));
  if (!c.il.empty()) {
    f.push_back(Bind("demos", c.demos));
    for (Field& a : DiscFields(c)) f.push_back(std::move(a));
    if (c.il == "vild") {
      for (Field& a : VildFields(c)) f.push_back(std::move(a));
    } else if (c.options) {
      for (Field& a : c.options->Fields()) {
        a.name = c.il + "." + a.name;
        f.push_back(std::move(a));
      }
    }
  }
  return f;
}

void Set(RlRunConfig& c, const std::string& key, const std::string& value, const std::string& where) {
  std::string name = SharedKeyAlias(key);
  if (name.rfind(c.algo + ".", 0) == 0) name = name.substr(c.algo.size() + 1);  // "trpo.max_kl" == "max_kl"
  std::vector<Field> fields = AllFields(c);
  for (Field& f : fields) {
    if (f.name == name) {
      try {
        f.set(value);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(where + ": " + e.what());
      }
      return;
    }
  }
  std::string known;
  for (const Field& f : fields) known += (known.empty() ? "" : ", ") + f.name;
  throw std::invalid_argument(where + ": unknown key '" + key + "' for " + c.algo + "; known keys: " + known);
}

std::string ScalarText(const YAML::Node& node) {
  if (node.IsNull()) return "";  // `physics:` with no value, as ToYaml writes an empty string
  if (node.IsSequence()) {
    std::string s = "[";
    for (size_t i = 0; i < node.size(); ++i) s += (i ? "," : "") + node[i].as<std::string>();
    return s + "]";
  }
  return node.as<std::string>();
}

// Nested maps become dotted keys: `vild: {loss: linear}` sets vild.loss. Keys in `skip` are left alone.
void ApplySection(RlRunConfig& c, const YAML::Node& section, const std::string& where, const std::string& prefix = "",
                  const std::string& skip = "") {
  if (!section) return;
  if (!section.IsMap()) throw std::invalid_argument(where + " must be a mapping of key: value");
  for (const auto& kv : section) {
    const std::string key = prefix + kv.first.as<std::string>();
    if (key == skip) continue;
    if (kv.second.IsMap()) {
      ApplySection(c, kv.second, where + "." + key, key + ".");
    } else {
      Set(c, key, ScalarText(kv.second), where + "." + key);
    }
  }
}

// A config file's YAML root, with errors that name the file (vild/core/yaml_file.h).
YAML::Node LoadYamlFile(const std::string& path) {
  return LoadYamlMapping(path, "config file", "default:, <env id>:");
}

// ApplySection with YAML's own conversion errors (a key that is a list, say) named by file and section.
void ApplyFileSection(RlRunConfig& c, const YAML::Node& section, const std::string& where,
                      const std::string& skip = "") {
  try {
    ApplySection(c, section, where, "", skip);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(where + ": " + e.what());
  }
}

void ValidateAll(const RlRunConfig& c) {
  c.trainer.Validate();
  if (c.algo == "trpo") c.agent.trpo.Validate();
  if (c.algo == "ppo") c.agent.ppo.Validate();
  if (c.algo == "sac") c.agent.sac.Validate();
  if (!c.il.empty()) c.disc.Validate();
  if (c.il == "vild") {
    il::VildConfig v = c.vild;
    v.disc = c.disc;
    v.Validate();
  } else if (c.options) {
    c.options->Validate();
  }
  if (c.inertia != "legacy" && c.inertia != "modern") {
    throw std::invalid_argument("inertia: '" + c.inertia + "' is unknown; expected legacy or modern");
  }
  ParsePhysicsOptions(c.physics);  // throws naming the physics key and value
}

}  // namespace

RlRunConfig LoadRlConfig(const std::string& yaml_path, const std::string& algo, const std::string& env) {
  RlRunConfig c;
  c.algo = algo;
  c.env = env;
  AlgoFields(c);  // rejects an unknown algo early
  const YAML::Node root = LoadYamlFile(yaml_path);
  ApplyFileSection(c, root["default"], yaml_path + ": default");
  ApplyFileSection(c, root[env], yaml_path + ": " + env);
  ValidateAll(c);
  return c;
}

RlRunConfig LoadVildConfig(const std::string& vild_yaml, const std::string& rl_config_dir, const std::string& env,
                           const std::string& rl) {
  return LoadMethodConfig("vild", vild_yaml, rl_config_dir, env, rl);
}

RlRunConfig LoadMethodConfig(const std::string& method, const std::string& vild_yaml, const std::string& rl_config_dir,
                             const std::string& env, const std::string& rl) {
  const il::Method& m = il::FindMethod(method);
  const YAML::Node root = LoadYamlFile(vild_yaml);
  std::string algo = rl;
  for (const char* section : {"default", env.c_str()}) {
    if (rl.empty() && root[section] && root[section].IsMap() && root[section]["rl"]) {
      if (!root[section]["rl"].IsScalar()) {
        throw std::invalid_argument(vild_yaml + ": " + section + ".rl must be trpo, ppo or sac");
      }
      algo = root[section]["rl"].as<std::string>();
    }
  }
  if (algo.empty()) algo = "trpo";
  RlRunConfig c = LoadRlConfig(rl_config_dir + "/" + algo + ".yaml", algo, env);
  c.il = method;
  if (m.options) c.options = m.options();
  if (m.defaults) m.defaults(c);
  if (algo == "ppo") c.disc.gp_lambda = 0.0;  // the reference code's PPO runs have no gradient penalty
  ApplyFileSection(c, root["default"], vild_yaml + ": default", "rl");
  ApplyFileSection(c, root[env], vild_yaml + ": " + env, "rl");
  ValidateAll(c);
  return c;
}

void ApplyOverride(RlRunConfig& config, const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw std::invalid_argument("--set '" + assignment + "' must have the form key=value");
  }
  RlRunConfig updated = config;  // all or nothing: a rejected value leaves `config` as it was
  Set(updated, Trim(assignment.substr(0, eq)), Trim(assignment.substr(eq + 1)), "--set " + assignment);
  ValidateAll(updated);
  config = std::move(updated);
}

std::string OverrideKey(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  return eq == std::string::npos ? "" : Trim(assignment.substr(0, eq));
}

std::string ToYaml(const RlRunConfig& config) {
  RlRunConfig c = config;
  std::ostringstream out;
  out << "algo: " << c.algo << "\nenv: " << c.env << "\nseed: " << c.seed << "\n";
  if (!c.il.empty()) out << "il: " << c.il << "\n";
  if (!c.init_policy.empty()) {
    std::string quoted;  // a YAML double-quoted scalar: any path survives the round trip
    for (char ch : c.init_policy) quoted += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
    out << "init_policy: \"" << quoted << "\"\n";
  }
  for (const Field& f : AllFields(c)) out << f.name << ": " << f.get() << "\n";
  return out.str();
}

static RlRunConfig FromYamlRoot(const YAML::Node& root, const std::string& origin);

RlRunConfig FromYaml(const std::string& yaml_text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(origin + ": " + e.what());
  }
  if (!root.IsMap()) throw std::invalid_argument(origin + ": is not a run configuration (a YAML mapping)");
  try {
    return FromYamlRoot(root, origin);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(origin + ": " + e.what());
  }
}

static RlRunConfig FromYamlRoot(const YAML::Node& root, const std::string& origin) {
  RlRunConfig c;
  if (!root["algo"] || !root["env"] || !root["seed"]) {
    throw std::invalid_argument(origin + ": needs algo, env and seed");
  }
  c.algo = root["algo"].as<std::string>();
  c.env = root["env"].as<std::string>();
  c.seed = root["seed"].as<uint64_t>();
  if (root["il"]) {
    c.il = root["il"].as<std::string>();
    const il::Method& m = il::FindMethod(c.il);
    if (m.options) c.options = m.options();
  }
  if (root["init_policy"]) c.init_policy = root["init_policy"].as<std::string>();
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key == "algo" || key == "env" || key == "seed" || key == "il" || key == "init_policy") continue;
    Set(c, key, ScalarText(kv.second), origin + ": " + key);
  }
  ValidateAll(c);
  return c;
}

}  // namespace vild::config
