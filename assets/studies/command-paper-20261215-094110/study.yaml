study: command=paper
description: 'Fig. 4-6: the three velocity commands, one reference (0.12 m, 0.2, 0.84
  s)'
command: gaitlab sweep command=paper train.total_timesteps=3145728 reuse=assets/recipe/study-screen2/stable-stdhalf1M-lrhalf1M-seed0
  reuse=assets/recipe/lateral-seed0 run.root=assets/studies
overrides:
- train.total_timesteps=3145728
jobs:
- name: forward-seed0
  variant: forward
  seed: 0
  overrides:
  - style=paper
  - command=forward
  - train.total_timesteps=3145728
  - train.seed=0
- name: lateral-seed0
  variant: lateral
  seed: 0
  overrides:
  - style=paper
  - command=lateral
  - train.total_timesteps=3145728
  - train.seed=0
- name: diagonal_back-seed0
  variant: diagonal_back
  seed: 0
  overrides:
  - style=paper
  - command=diagonal_back
  - train.total_timesteps=3145728
  - train.seed=0
