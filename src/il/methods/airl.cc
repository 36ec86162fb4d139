// AIRL (Fu et al. 2018) as the reference code runs it (vild_method.md §2.6): the two-class cross-entropy on the
// logits [alpha log pi(a|s), r(s, a)], i.e. D = e^r / (e^r + pi^alpha), with r = 5 sigmoid(d) bounded; alpha is
// the RL's entropy coefficient (SAC: its current alpha), log pi the current policy's density of the row's action
// (demonstrations: of the noisy u), detached. The RL reward is r alone.
#include "vild/il/adversarial.h"

namespace vild::il {
namespace {

class Airl final : public AdversarialLearner {
 public:
  explicit Airl(const MethodSetup& s) : AdversarialLearner("airl", s, MakeRewardNet(s), Rule(s.config.disc)) {}

  // Logistic loss on the bounded output minus alpha log pi.
  static DiscriminatorRule Rule(const DiscriminatorConfig& c) {
    DiscriminatorRule r;
    r.loss = DiscLoss::kLogistic;
    r.bounded = true;
    r.bound = c.reward_bound;
    return r;
  }

 protected:
  void Prepare(DiscriminatorBatch& batch, const rl::LearnerContext& context) override {
    if (context.policy == nullptr) throw std::logic_error("airl: the trainer passed no policy density");
    const double alpha = context.entropy_coef;
    batch.real_offset = alpha * context.policy->LogProb(batch.real_obs, batch.real_actions);  // (b)
    batch.fake_offset = alpha * context.policy->LogProb(batch.fake_obs, batch.fake_actions);  // (f)
  }
};

Method MakeAirl() {
  Method m;
  m.name = "airl";
  m.summary = "AIRL: D = e^r / (e^r + pi^alpha) on (s, u), reward r = 5 sigmoid(d)";
  m.defaults = [](config::RlRunConfig& c) { c.disc.loss = "linear"; };  // the bounded r; the loss is AIRL's own
  m.learner = [](const MethodSetup& s) -> std::unique_ptr<rl::RewardLearner> { return std::make_unique<Airl>(s); };
  return m;
}

}  // namespace

VILD_REGISTER_METHOD(MakeAirl());

}  // namespace vild::il
