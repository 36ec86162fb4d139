// Maximum-entropy IRL in its adversarial form (vild_method.md §2.6, "MaxEnt-IRL"): the linear loss
// -(E_demo r - E_agent r) on the bounded reward r = 5 sigmoid(d), plus the gradient penalty; the reward is r.
#include "vild/il/adversarial.h"

VILD_REGISTER_METHOD(vild::il::PlainAdversarialMethod(
    "meirl", "MaxEnt-IRL: linear loss on the bounded reward 5 sigmoid(d) of (s, u)", "linear"));
