// Maximum-entropy IRL in its adversarial form (vild_method.md §2.6, "MaxEnt-IRL"): the linear loss
// -(E_demo r - E_agent r) on the bounded reward r = 5 sigmoid(d), plus the gradient penalty; the reward is r.
#include "vild/il/adversarial.h"

namespace vild::il {
namespace {

Method MakeMeIrl() {
  Method m;
  m.name = "meirl";
  m.summary = "MaxEnt-IRL: linear loss on the bounded reward 5 sigmoid(d) of (s, u)";
  m.defaults = [](config::RlRunConfig& c) { c.disc.loss = "linear"; };
  m.learner = [](const MethodSetup& s) -> std::unique_ptr<rl::RewardLearner> {
    return std::make_unique<AdversarialLearner>("meirl", s, MakeRewardNet(s), DiscriminatorRule::FromConfig(s.config.disc));
  };
  return m;
}

}  // namespace

VILD_REGISTER_METHOD(MakeMeIrl());

}  // namespace vild::il
