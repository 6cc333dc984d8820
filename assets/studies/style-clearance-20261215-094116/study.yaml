study: style=clearance
description: 'Fig. 7-8: foot clearance h - dh of 0.12 m vs 0.20 m at command (0.6,
  0)'
command: gaitlab sweep style=clearance train.total_timesteps=3145728 reuse=assets/recipe/study-screen2/stable-stdhalf1M-lrhalf1M-seed0
  reuse=assets/recipe/clearance_0.20-seed0 run.root=assets/studies
overrides:
- train.total_timesteps=3145728
jobs:
- name: clearance_0.12-seed0
  variant: clearance_0.12
  seed: 0
  overrides:
  - command=forward
  - style=paper
  - train.total_timesteps=3145728
  - train.seed=0
- name: clearance_0.20-seed0
  variant: clearance_0.20
  seed: 0
  overrides:
  - command=forward
  - style=clearance_0.20
  - train.total_timesteps=3145728
  - train.seed=0
