study: style=period
description: 'Fig. 10: gait period T of 0.84 s vs 0.72 s at command (0.6, 0)'
command: gaitlab sweep style=period seeds=2 train.total_timesteps=4194304 train.stop_after_in_style=4
  reuse=assets/styles/paper-seed0 reuse=assets/styles/paper-seed1 reuse=assets/styles/period_0.72-seed0
  reuse=assets/styles/period_0.72-seed1 run.root=assets/studies
overrides:
- train.total_timesteps=4194304
- train.stop_after_in_style=4
jobs:
- name: period_0.84-seed0
  variant: period_0.84
  seed: 0
  overrides:
  - command=forward
  - style=paper
  - train.total_timesteps=4194304
  - train.stop_after_in_style=4
  - train.seed=0
- name: period_0.72-seed0
  variant: period_0.72
  seed: 0
  overrides:
  - command=forward
  - style=period_0.72
  - train.total_timesteps=4194304
  - train.stop_after_in_style=4
  - train.seed=0
- name: period_0.84-seed1
  variant: period_0.84
  seed: 1
  overrides:
  - command=forward
  - style=paper
  - train.total_timesteps=4194304
  - train.stop_after_in_style=4
  - train.seed=1
- name: period_0.72-seed1
  variant: period_0.72
  seed: 1
  overrides:
  - command=forward
  - style=period_0.72
  - train.total_timesteps=4194304
  - train.stop_after_in_style=4
  - train.seed=1
