study: style=period
description: 'Fig. 10: gait period T of 0.84 s vs 0.72 s at command (0.6, 0)'
command: gaitlab sweep style=period train.total_timesteps=3145728 reuse=assets/recipe/study-screen2/stable-stdhalf1M-lrhalf1M-seed0
  run.root=assets/studies
overrides:
- train.total_timesteps=3145728
jobs:
- name: period_0.84-seed0
  variant: period_0.84
  seed: 0
  overrides:
  - command=forward
  - style=paper
  - train.total_timesteps=3145728
  - train.seed=0
- name: period_0.72-seed0
  variant: period_0.72
  seed: 0
  overrides:
  - command=forward
  - style=period_0.72
  - train.total_timesteps=3145728
  - train.seed=0
