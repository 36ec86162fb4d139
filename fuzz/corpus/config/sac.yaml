# SAC hyper-parameters (the VILD reference code's; vild_method.md §2.3).
default:
  gamma: 0.99
  tau: 0.005
  batch_size: 256
  replay_capacity: 1000000
  update_after: 1000
  random_steps: 10000
  actor_lr: 0.0003
  critic_lr: 0.0003
  alpha_lr: 0.0003
  hidden: [100, 100]
  activation: relu
  steps: 1000000
  eval_every: 1000        # the paper logs max_step / 1000
  eval_episodes: 10
  checkpoint_every: 50000
Humanoid-v2: {}
Pendulum-v0:
  steps: 20000
  eval_every: 1000
