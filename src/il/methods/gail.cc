// GAIL (Ho & Ermon 2016) as the reference code runs it (vild_method.md §2.6): the logistic loss on the unbounded
// logit, real label 1 (swapped with disc.negative_reward), reward -log(1 - D) = softplus(d).
#include "vild/il/adversarial.h"

VILD_REGISTER_METHOD(vild::il::PlainAdversarialMethod("gail", "GAIL: logistic discriminator on (s, u), reward -log(1 - D)",
                                                      "log-sigmoid"));
