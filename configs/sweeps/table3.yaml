# Table 3 of the paper (vild_method.md §1.11): every method on the four MuJoCo tasks with Gaussian and TSD noise,
# Pendulum and LunarLander, seeds 1-5, each job at its method config's budget (the paper's: 5M steps for the TRPO
# and PPO tasks, 1M for Humanoid's SAC; configs/<method>.yaml). `vild sweep configs/sweeps/table3.yaml --jobs 2`
# runs it all (days on 2 cores: take slices with --env / --noise / --method / --seeds, or --steps 1M for a quick,
# labelled look). Datasets: <data>/<env>_<noise>.h5, generated with the shipped experts when missing.
out: runs/table3          # relative to the working directory
data: ../../datasets      # relative to this file
seeds: 1-5
tasks:
  - {env: HalfCheetah-v2, noise: [gaussian, tsd]}
  - {env: Ant-v2, noise: [gaussian, tsd]}
  - {env: Walker2d-v2, noise: [gaussian, tsd]}
  - {env: Humanoid-v2, noise: [gaussian, tsd]}
  - {env: Pendulum-v0, noise: [gaussian]}
  - {env: LunarLanderContinuous-v2, noise: [pd-gain]}
methods:
  - vild                                                             # VILD (IS)
  - {name: vild-nois, algo: vild, set: [vild.importance_sampling=none]}  # VILD (w/o IS)
  - meirl
  - gail
  - airl
  - vail
  - infogail
  - bc
  - bcd
  - coteaching
