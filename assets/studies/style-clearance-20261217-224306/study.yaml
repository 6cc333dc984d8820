study: style=clearance
description: 'Fig. 7-8: foot clearance h - dh of 0.12 m vs 0.20 m at command (0.6,
  0)'
command: gaitlab sweep style=clearance seeds=2 train.total_timesteps=4194304 train.stop_after_in_style=4
  reuse=assets/recipe/style-screen/clearance_0.20-curriculum1Mto2M-seed0 reuse=assets/styles/clearance_0.20-seed1
  reuse=assets/styles/paper-seed0 reuse=assets/styles/paper-seed1 run.root=assets/studies
overrides:
- train.total_timesteps=4194304
- train.stop_after_in_style=4
jobs:
- name: clearance_0.12-seed0
  variant: clearance_0.12
  seed: 0
  overrides:
  - command=forward
  - style=paper
  - train.total_timesteps=4194304
  - train.stop_after_in_style=4
  - train.seed=0
- name: clearance_0.20-seed0
  variant: clearance_0.20
  seed: 0
  overrides:
  - command=forward
  - style=clearance_0.20
  - train.total_timesteps=4194304
  - train.stop_after_in_style=4
  - train.seed=0
- name: clearance_0.12-seed1
  variant: clearance_0.12
  seed: 1
  overrides:
  - command=forward
  - style=paper
  - train.total_timesteps=4194304
  - train.stop_after_in_style=4
  - train.seed=1
- name: clearance_0.20-seed1
  variant: clearance_0.20
  seed: 1
  overrides:
  - command=forward
  - style=clearance_0.20
  - train.total_timesteps=4194304
  - train.stop_after_in_style=4
  - train.seed=1
