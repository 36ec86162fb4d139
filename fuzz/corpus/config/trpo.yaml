# TRPO hyper-parameters, RL-Zoo style: `default` applies to every env, a section per env id overrides it.
# Values are the VILD reference code's (vild_method.md §2.3); `vild rl --set key=value` overrides any key.
default:
  gamma: 0.995
  gae_lambda: 0.97
  min_batch_steps: 1000
  max_kl: 0.01
  damping: 0.1
  cg_iterations: 10
  line_search_steps: 10
  accept_ratio: 0.1
  entropy_coef: 0.0001
  value_lr: 0.0003
  value_epochs: 3
  value_batch: 128
  hidden: [100, 100]
  activation: tanh
  log_std_min: -20        # floor of the policy's log-std (the reference's clamp)
  policy_mean: tanh       # mean = tanh(net) in [-1, 1] (the reference); linear: unbounded, as SB3 (the env clips)
  fisher: reference       # the reference code's Fisher-vector product: the exact Gaussian Fisher ("analytic") plus 2v
                          # on the first N x act_dim parameters (its slice std_index + M.shape[0]); docs/benchmarks.md
  steps: 5000000
  eval_every: 5000        # the paper logs max_step / 1000
  eval_episodes: 10
  checkpoint_every: 50000
HalfCheetah-v2: {}
Ant-v2: {}
Walker2d-v2: {}
Hopper-v2: {}
Pendulum-v0:
  steps: 1000000
  eval_every: 5000
