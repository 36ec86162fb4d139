// Co-teaching (Han et al. 2018) as the reference code's COBC (vild_method.md §2.6 "COBC exactly"): two BC networks
// rank the batch's rows by their own per-row loss; each keeps its int((1 - rate) B) smallest and the other network
// learns on them. The rate ramps as linspace(0, 0.4, 10) over the first 10 "epochs" of N / B steps, then stays 0.4.
// Only the first network is tested and saved as the policy.
#include "vild/il/offline.h"
#include "../../rl/internal.h"

namespace vild::il {
namespace {

struct CoTeachingOptions : OfflineOptions {
  double forget_rate = 0.4;
  int ramp_epochs = 10;
  std::vector<config::Field> Fields() {
    std::vector<config::Field> f = OfflineOptions::Fields();
    f.push_back(config::Bind("forget_rate", forget_rate));
    f.push_back(config::BindInt("ramp_epochs", ramp_epochs));
    return f;
  }
  void Validate() const {
    OfflineOptions::Validate("coteaching");
    rl::internal::Require("coteaching", forget_rate >= 0 && forget_rate < 1, "forget_rate", forget_rate, "in [0, 1)");
    rl::internal::Require("coteaching", ramp_epochs >= 1, "ramp_epochs", ramp_epochs, ">= 1");
  }
};

class CoTeaching final : public OfflineAgent {
 public:
  CoTeaching(const MethodSetup& s, const CoTeachingOptions& o) : OfflineAgent("coteaching", s, o), o_(o) {
    second_ = MakePolicy();
    second_opt_ = MakeOptimizer(*second_);
  }

 protected:
  rl::Metrics Step(const DemoRows& rows) override {
    const double per_epoch = static_cast<double>(sampler_.demos().size()) / static_cast<double>(o_.batch_size);
    const double rate = ForgetRate(steps_, per_epoch, o_.forget_rate, o_.ramp_epochs);
    const torch::Tensor l1 = RowLoss(*policy_, rows, rows.u), l2 = RowLoss(*second_, rows, rows.u);  // (B) each
    const CoTeachingRows pick = SelectSmallLoss(l1, l2, rate);
    const torch::Tensor loss1 = l1.index_select(0, pick.for_first).mean();
    const torch::Tensor loss2 = l2.index_select(0, pick.for_second).mean();
    opt_->zero_grad();
    second_opt_->zero_grad();
    (loss1 + loss2).backward();  // the two networks share no parameter
    opt_->step();
    second_opt_->step();
    return {{"train/loss", loss1.item<double>()},
            {"train/loss_second", loss2.item<double>()},
            {"train/forget_rate", rate},
            {"train/kept_rows", static_cast<double>(pick.for_first.size(0))}};
  }
  std::vector<std::string> StepKeys() const override {
    return {"train/loss", "train/loss_second", "train/forget_rate", "train/kept_rows"};
  }
  void SaveExtra(torch::serialize::OutputArchive& a) const override {
    rl::internal::WriteSub(a, "second_policy", *second_);
    rl::internal::WriteSub(a, "second_optimizer", *second_opt_);
  }
  void LoadExtra(torch::serialize::InputArchive& a) override {
    rl::internal::ReadSub(a, "second_policy", *second_);
    rl::internal::ReadSub(a, "second_optimizer", *second_opt_);
  }

 private:
  CoTeachingOptions o_;
  nn::SquashedGaussianPolicy second_{nullptr};
  std::unique_ptr<torch::optim::Optimizer> second_opt_;
};

}  // namespace

VILD_REGISTER_METHOD((OfflineMethod<CoTeaching, CoTeachingOptions>(
    "coteaching", "Co-teaching: two BC networks that exchange their small-loss rows (offline)")));

}  // namespace vild::il
