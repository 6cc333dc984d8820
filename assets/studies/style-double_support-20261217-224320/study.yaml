study: style=double_support
description: 'Fig. 9: double-support ratio dh/h of 0.2 vs 0.3 at command (0.6, 0)'
command: gaitlab sweep style=double_support seeds=2 train.total_timesteps=4194304
  train.stop_after_in_style=4 reuse=assets/recipe/style-screen/double_support_0.3-curriculum1Mto2M-seed0
  reuse=assets/styles/double_support_0.3-seed1 reuse=assets/styles/paper-seed0 reuse=assets/styles/paper-seed1
  run.root=assets/studies
overrides:
- train.total_timesteps=4194304
- train.stop_after_in_style=4
jobs:
- name: double_support_0.2-seed0
  variant: double_support_0.2
  seed: 0
  overrides:
  - command=forward
  - style=paper
  - train.total_timesteps=4194304
  - train.stop_after_in_style=4
  - train.seed=0
- name: double_support_0.3-seed0
  variant: double_support_0.3
  seed: 0
  overrides:
  - command=forward
  - style=double_support_0.3
  - train.total_timesteps=4194304
  - train.stop_after_in_style=4
  - train.seed=0
- name: double_support_0.2-seed1
  variant: double_support_0.2
  seed: 1
  overrides:
  - command=forward
  - style=paper
  - train.total_timesteps=4194304
  - train.stop_after_in_style=4
  - train.seed=1
- name: double_support_0.3-seed1
  variant: double_support_0.3
  seed: 1
  overrides:
  - command=forward
  - style=double_support_0.3
  - train.total_timesteps=4194304
  - train.stop_after_in_style=4
  - train.seed=1
