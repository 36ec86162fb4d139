# BC (offline: learns from the demonstrations alone; vild_method.md §2.3 "BC family", §2.6). One trainer step is one
# gradient step on a uniform batch of 256: the paper's 1M steps, evaluated (10 greedy episodes) every 1000 steps.
# `rl: sac` only supplies the trainer keys' defaults; no RL runs. The method's own keys sit under `bc:`.
default:
  rl: sac
  steps: 1000000
  eval_every: 1000
  eval_episodes: 10
  checkpoint_every: 50000
  bc:
    activation: tanh
Humanoid-v2:
  bc:
    activation: relu     # the reference's BC family uses relu on Humanoid
