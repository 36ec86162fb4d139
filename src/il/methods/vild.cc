// VILD (the paper's method) in the method registry: `vild train --algo vild`.
#include "vild/il/method.h"
#include "vild/il/vild.h"
#include "vild/il/vild_run.h"

namespace vild::il {
namespace {

Method MakeVildMethod() {
  Method m;
  m.name = "vild";
  m.summary = "VILD: reward, noise model C(k) and posterior q_psi, importance-sampled reward updates";
  m.prepare_demos = [](const config::RlRunConfig& c, data::Dataset demos) {
    if (c.vild.demo_pairing == "next-state") demos = data::PairWithNextState(demos, c.demos);
    if (c.vild.split_by_episode) demos = data::SplitByEpisode(demos);  // K = N
    return demos;
  };
  m.learner = [](const MethodSetup& s) -> std::unique_ptr<rl::RewardLearner> {
    VildConfig v = s.config.vild;
    v.disc = s.config.disc;
    auto vild = std::make_unique<Vild>(s.demos, v, s.config.algo, s.config.trainer.total_steps, s.config.seed);
    return std::make_unique<VildLearner>(std::move(vild), s.demos, s.out_dir);
  };
  return m;
}

}  // namespace

VILD_REGISTER_METHOD(MakeVildMethod());

}  // namespace vild::il
