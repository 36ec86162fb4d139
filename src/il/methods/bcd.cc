// BC-D: the naive model of vild_method.md §1.2 fitted by maximum likelihood, as the reference code's DBC runs it
// (§2.6 "DBC exactly"). VILD's posterior q_psi(a | s, u, k) (state-independent per-k log-std, tanh-squashed
// antithetic samples, mean pre-trained toward u) and noise model C(k), with the policy's tanh mean in place of the
// reward. Per step on one uniform batch:
//   (i)   q_psi: [mean(1/2 (mu_pi(s) - a+-)^2 + q_entropy log q(a+-)) + mean 1/2 (u - a+-)^2 / c] x min(c);
//   (ii)  omega: mean 1/2 (u - a)^2 / c + 1/2 mean log c, a a fresh q_psi sample;
//   (iii) the policy: 1/2 mean((a - mu_pi(s))^2), a another fresh sample.
// Like VILD it writes the demonstrators' ranking by c_k at every evaluation.
#include "vild/il/offline.h"
#include "vild/il/posterior.h"
#include "vild/il/vild_run.h"
#include "vild/nn/optim.h"
#include "../../rl/internal.h"

namespace vild::il {
namespace {

struct BcdOptions : OfflineOptions {
  int64_t bc_steps = 1000;     // q_psi's mean pre-trained toward u, as VILD's
  double q_entropy = 0.001;    // weight of log q in the q_psi loss
  double log_c_init = -1.0;
  double posterior_lr = 3e-4;
  double noise_lr = 3e-4;
  std::vector<config::Field> Fields() {
    std::vector<config::Field> f = OfflineOptions::Fields();
    for (auto& x : {config::BindInt("bc_steps", bc_steps), config::Bind("q_entropy", q_entropy),
                    config::Bind("log_c_init", log_c_init), config::Bind("posterior_lr", posterior_lr),
                    config::Bind("noise_lr", noise_lr)}) {
      f.push_back(x);
    }
    return f;
  }
  void Validate() const {
    OfflineOptions::Validate("bcd");
    rl::internal::Require("bcd", bc_steps >= 0, "bc_steps", bc_steps, ">= 0");
    rl::internal::Require("bcd", q_entropy >= 0, "q_entropy", q_entropy, ">= 0");
    rl::internal::Require("bcd", std::isfinite(log_c_init), "log_c_init", log_c_init, "finite");
    rl::internal::Require("bcd", posterior_lr > 0, "posterior_lr", posterior_lr, "> 0");
    rl::internal::Require("bcd", noise_lr > 0, "noise_lr", noise_lr, "> 0");
  }
};

class Bcd final : public OfflineAgent, public DemonstratorRanking {
 public:
  Bcd(const MethodSetup& s, const BcdOptions& o)
      : OfflineAgent("bcd", s, o), o_(o), log_(s.out_dir, s.demos) {
    const int64_t ds = s.spec.obs_dim(), da = s.spec.act_dim(), k = sampler_.demos().num_demonstrators();
    q_psi_ = Posterior(ds, da, k, o.hidden, nn::ParseActivation(o.activation), /*state_dependent_std=*/false);
    ResetPosterior(*q_psi_, gen_);
    noise_ = NoiseModel(k, da, o.log_c_init);
    q_opt_ = std::make_unique<nn::FusedAdam>(q_psi_->parameters(), torch::optim::AdamOptions(o.posterior_lr));
    noise_opt_ = std::make_unique<nn::FusedAdam>(noise_->parameters(), torch::optim::AdamOptions(o.noise_lr));
  }

  std::vector<DemonstratorQuality> Quality() const override {
    std::vector<double> shares;  // uniform batches: each k's share of the rows
    for (const auto& r : sampler_.demos().ranges) {
      shares.push_back(static_cast<double>(r.size()) / static_cast<double>(sampler_.demos().size()));
    }
    return QualityOf(*noise_, shares);
  }
  void OnEvaluate(int64_t steps) override { log_.Write(MakeQualityReport(Quality(), setup_.demos, steps)); }
  void OnResume(int64_t steps) override { log_.OnResume(steps); }

 protected:
  rl::Metrics Step(const DemoRows& rows) override {
    if (steps_ == 0) {  // before the first step of a fresh run (a resumed one has its trained q_psi)
      const DemoTensors& d = sampler_.demos();
      PretrainPosteriorMean(*q_psi_, d.obs, d.actions, d.k, o_.bc_steps, o_.batch_size, o_.posterior_lr);
    }
    const int64_t b = rows.obs.size(0), da = rows.u.size(1);
    torch::Tensor mu_pi;  // (B, da) the policy's tanh mean, detached in (i)
    {
      torch::NoGradGuard no_grad;
      mu_pi = policy_->forward(rows.obs).mean;
    }
    // (i) q_psi on an antithetic pair
    const torch::Tensor eps = at::randn({b, da}, gen_, torch::kFloat32);  // (B, da)
    const PosteriorImpl::Dist dist = q_psi_->forward(rows.obs, rows.u, rows.k);
    const PosteriorImpl::Dist dist2{torch::cat({dist.mean, dist.mean}), torch::cat({dist.log_std, dist.log_std})};
    const auto pair = q_psi_->SampleWithNoise(dist2, torch::cat({eps, -eps}));  // (2B, da), (2B)
    const torch::Tensor c2 = noise_->C(torch::cat({rows.k, rows.k})).detach();  // (2B, da)
    const torch::Tensor fit = 0.5 * (torch::cat({mu_pi, mu_pi}) - pair.action).pow(2) + o_.q_entropy * pair.log_prob.unsqueeze(1);
    const torch::Tensor err = 0.5 * (torch::cat({rows.u, rows.u}) - pair.action).pow(2) / c2;
    const torch::Tensor q_loss = (fit.mean() + err.mean()) * c2.min();
    q_opt_->zero_grad();
    q_loss.backward();
    q_opt_->step();
    // (ii) omega on a fresh sample
    const torch::Tensor c = noise_->C(rows.k);  // (B, da)
    const torch::Tensor a_noise = Sample(rows);
    const torch::Tensor noise_loss = 0.5 * (rows.u - a_noise).pow(2).div(c).mean() + 0.5 * c.log().mean();
    noise_opt_->zero_grad();
    noise_loss.backward();
    noise_opt_->step();
    // (iii) the policy toward another fresh sample
    const torch::Tensor a = Sample(rows);
    const torch::Tensor loss = RowLoss(*policy_, rows, a).mean();
    opt_->zero_grad();
    loss.backward();
    opt_->step();
    return {{"train/loss", loss.item<double>()},
            {"train/posterior_loss", q_loss.item<double>()},
            {"train/noise_loss", noise_loss.item<double>()}};
  }
  std::vector<std::string> StepKeys() const override {
    return {"train/loss", "train/posterior_loss", "train/noise_loss"};
  }
  void SaveExtra(torch::serialize::OutputArchive& a) const override {
    rl::internal::WriteSub(a, "q_psi", *q_psi_);
    rl::internal::WriteSub(a, "noise_model", *noise_);
    rl::internal::WriteSub(a, "posterior_optimizer", *q_opt_);
    rl::internal::WriteSub(a, "noise_optimizer", *noise_opt_);
  }
  void LoadExtra(torch::serialize::InputArchive& a) override {
    rl::internal::ReadSub(a, "q_psi", *q_psi_);
    rl::internal::ReadSub(a, "noise_model", *noise_);
    rl::internal::ReadSub(a, "posterior_optimizer", *q_opt_);
    rl::internal::ReadSub(a, "noise_optimizer", *noise_opt_);
  }

 private:
  torch::Tensor Sample(const DemoRows& rows) {  // one q_psi sample per row, detached: (B, da)
    torch::NoGradGuard no_grad;
    const torch::Tensor eps = at::randn({rows.obs.size(0), rows.u.size(1)}, gen_, torch::kFloat32);
    return q_psi_->SampleWithNoise(q_psi_->forward(rows.obs, rows.u, rows.k), eps).action;
  }

  BcdOptions o_;
  QualityLog log_;
  Posterior q_psi_{nullptr};
  NoiseModel noise_{nullptr};
  std::unique_ptr<torch::optim::Optimizer> q_opt_, noise_opt_;
};

}  // namespace

VILD_REGISTER_METHOD((OfflineMethod<Bcd, BcdOptions>(
    "bcd", "BC-D: the naive diverse-quality model (q_psi, C(k)) fitted by maximum likelihood (offline)")));

}  // namespace vild::il
