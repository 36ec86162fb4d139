// Behaviour cloning as the reference code runs it (vild_method.md §2.6 "BC exactly"): 1/2 mean((tanh-mean(s) - u)^2)
// over batch and dims, Adam 3e-4 with weight decay 1e-5, uniform batches of 256, 1M gradient steps.
#include "vild/il/offline.h"

namespace vild::il {
namespace {

struct BcOptions : OfflineOptions {
  void Validate() const { OfflineOptions::Validate("bc"); }
};

class Bc final : public OfflineAgent {
 public:
  Bc(const MethodSetup& s, const OfflineOptions& o) : OfflineAgent("bc", s, o) {}

 protected:
  rl::Metrics Step(const DemoRows& rows) override {
    const torch::Tensor loss = RowLoss(*policy_, rows, rows.u).mean();
    opt_->zero_grad();
    loss.backward();
    opt_->step();
    return {{"train/loss", loss.item<double>()}};
  }
  std::vector<std::string> StepKeys() const override { return {"train/loss"}; }
};

}  // namespace

VILD_REGISTER_METHOD((OfflineMethod<Bc, BcOptions>(
    "bc", "BC: the tanh-mean policy regressed to u (offline)")));

}  // namespace vild::il
