# PPO hyper-parameters (the VILD reference code's; vild_method.md §2.3).
default:
  gamma: 0.99
  gae_lambda: 0.97
  min_batch_steps: 1000
  clip: 0.2
  max_epochs: 80
  target_kl: 0.01
  kl_stop: after_step     # the reference code's early stop: the epoch that sees the KL over 1.5 x target_kl still
                          # takes its step ("before_step": Spinning Up's and SB3's); docs/benchmarks.md
  entropy_coef: 0.0001
  policy_lr: 0.0003
  value_lr: 0.0003
  hidden: [100, 100]
  activation: relu
  log_std_min: -20        # floor of the policy's log-std (the reference's clamp)
  policy_mean: tanh       # mean = tanh(net) in [-1, 1] (the reference); linear: unbounded, as SB3 (the env clips)
  steps: 5000000
  eval_every: 5000
  eval_episodes: 10
  checkpoint_every: 50000
LunarLanderContinuous-v2: {}
HalfCheetah-v2: {}
