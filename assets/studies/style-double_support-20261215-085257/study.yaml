study: style=double_support
description: 'Fig. 9: double-support ratio dh/h of 0.2 vs 0.3 at command (0.6, 0)'
command: gaitlab sweep style=double_support train.total_timesteps=3145728 reuse=assets/recipe/study-screen2/stable-stdhalf1M-lrhalf1M-seed0
  run.root=assets/studies
overrides:
- train.total_timesteps=3145728
jobs:
- name: double_support_0.2-seed0
  variant: double_support_0.2
  seed: 0
  overrides:
  - command=forward
  - style=paper
  - train.total_timesteps=3145728
  - train.seed=0
- name: double_support_0.3-seed0
  variant: double_support_0.3
  seed: 0
  overrides:
  - command=forward
  - style=double_support_0.3
  - train.total_timesteps=3145728
  - train.seed=0
