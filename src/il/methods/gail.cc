// GAIL (Ho & Ermon 2016) as the reference code runs it (vild_method.md §2.6): the logistic loss on the unbounded
// logit, real label 1 (swapped with disc.negative_reward), reward -log(1 - D) = softplus(d).
#include "vild/il/adversarial.h"

namespace vild::il {
namespace {

Method MakeGail() {
  Method m;
  m.name = "gail";
  m.summary = "GAIL: logistic discriminator on (s, u), reward -log(1 - D)";
  m.defaults = [](config::RlRunConfig& c) { c.disc.loss = "log-sigmoid"; };
  m.learner = [](const MethodSetup& s) -> std::unique_ptr<rl::RewardLearner> {
    return std::make_unique<AdversarialLearner>("gail", s, MakeRewardNet(s), DiscriminatorRule::FromConfig(s.config.disc));
  };
  return m;
}

}  // namespace

VILD_REGISTER_METHOD(MakeGail());

}  // namespace vild::il
