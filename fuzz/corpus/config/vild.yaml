# VILD run settings per env id (RL-Zoo style): `rl` picks the RL inner loop, whose hyper-parameters come from
# configs/<rl>.yaml; any RL or trainer key may be overridden here; VILD's own keys sit under `vild:`.
# Values are the paper's per-task settings as the reference code runs them (vild_method.md §1.11, §2.3).
# `vild train --set vild.importance_sampling=none` gives "VILD (w/o IS)".
default:
  rl: trpo
  vild:
    loss: linear              # r = 5 sigmoid(d); gradient penalty 10 (0 when rl is ppo)
    importance_sampling: truncated
    noise_model: gaussian
    reward_updates: 5
    q_steps: 10
    q_steps_late: 1
    bc_steps: 1000
# HalfCheetah: on the shipped datasets/HalfCheetah-v2_gaussian.h5, `--set vild.importance_sampling=unit` (weights 1,
# the reference's per_alpha 3; not the paper's setting) scores 4511 +- 37 over 5 seeds, the then default 3493 +- 257
# (docs/benchmarks.md, HalfCheetah (8)); with the truncated weights kept, `--set log_std_min=-1.386294` (std >= 0.25)
# scores 4030 +- 324, both 4825 +- 72 (HalfCheetah (9)). These three were measured with the exact Fisher
# (`fisher=analytic`); with configs/trpo.yaml's `fisher: reference` (the reference code's) the defaults score
# 4103 +- 83 (4080 +- 63 over seeds 1-9), with the std floor as well 4766 +- 117 and with unit weights instead
# 4536.8 +- 62.1 (HalfCheetah (10)). On datasets/HalfCheetah-v2_tsd.h5 the std floor scores 4508 +- 83 over seeds
# 1-5, the defaults 3398 +- 86 (docs/benchmarks.md, HalfCheetah TSD).
HalfCheetah-v2: {rl: trpo}
Ant-v2: {rl: trpo}
Walker2d-v2: {rl: trpo}
Hopper-v2: {rl: trpo}
Humanoid-v2: {rl: sac}
# Pendulum: aligned pairs (the default); the reference's shifted pairs, `--set vild.demo_pairing=next-state`,
# score -347.2 +- 71.6 over seeds 1-5 against -457.0 +- 228.3, but with a lower median (-306 against -231):
# docs/benchmarks.md. The tanh policy mean saturates on one seed in eleven (seed 2, -1369.1); an unbounded mean,
# `--set policy_mean=linear` (not the paper's setting), fails on none: -272.3 +- 16.3 over seeds 1-11 against
# -350.9 +- 102.3, with a lower median (-257 against -239).
Pendulum-v0:
  rl: trpo
  vild:
    loss: log-sigmoid
# LunarLander: the paper learned from the reference's files, which pair each action with the state after it
# (vild_method.md §4.1), so `demo_pairing: next-state` feeds VILD those pairs from our aligned file: 141.8 +- 35.8
# over seeds 1-5, 106.1 +- 23.7 over 1-11 (docs/benchmarks.md, "The reference's pairing"); with `aligned` pairs
# 25.0 +- 69.3 and 41.2 +- 36.4 ("The reference's early stop" and the pairing table). With aligned pairs
# `--set log_std_min=-2.302585` (std >= 0.1, not the paper's setting) lands all five: 223.1 +- 2.8.
LunarLanderContinuous-v2:
  rl: ppo
  vild:
    loss: log-sigmoid
    negative_reward: true
    demo_pairing: next-state
