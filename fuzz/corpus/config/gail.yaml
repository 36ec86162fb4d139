# GAIL run settings per env id, as configs/vild.yaml: `rl` picks the RL inner loop (configs/<rl>.yaml), the shared
# discriminator keys sit under `disc:`. The paper's per-task settings (vild_method.md §1.11, §2.3): TRPO 5M steps on
# the MuJoCo tasks and Pendulum, SAC 1M on Humanoid, PPO on LunarLander (no gradient penalty there).
# GAIL: the logistic loss on the unbounded logit, reward -log(1 - D) (vild_method.md §2.6).
default:
  rl: trpo
  disc:
    loss: log-sigmoid
    updates: 5
HalfCheetah-v2: {rl: trpo}
Ant-v2: {rl: trpo}
Walker2d-v2: {rl: trpo}
Hopper-v2: {rl: trpo}
Humanoid-v2: {rl: sac}
Pendulum-v0: {rl: trpo}
LunarLanderContinuous-v2:
  rl: ppo
  disc:
    negative_reward: true   # the reference's LunarLander runs (--bce_negative 1)
