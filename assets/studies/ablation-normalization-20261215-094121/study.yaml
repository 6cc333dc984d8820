study: ablation=normalization
description: 'Fig. 11: is normalizing the imitation reward (eq. 3) needed?'
command: gaitlab sweep ablation=normalization train.total_timesteps=3145728 reuse=assets/recipe/study-screen2/stable-stdhalf1M-lrhalf1M-seed0
  reuse=assets/recipe/default-seed1 run.root=assets/studies
overrides:
- train.total_timesteps=3145728
jobs:
- name: none-seed0
  variant: none
  seed: 0
  overrides:
  - ablation=none
  - train.total_timesteps=3145728
  - train.seed=0
- name: unnormalized-seed0
  variant: unnormalized
  seed: 0
  overrides:
  - ablation=unnormalized
  - train.total_timesteps=3145728
  - train.seed=0
- name: none-seed1
  variant: none
  seed: 1
  overrides:
  - ablation=none
  - train.total_timesteps=3145728
  - train.seed=1
- name: unnormalized-seed1
  variant: unnormalized
  seed: 1
  overrides:
  - ablation=unnormalized
  - train.total_timesteps=3145728
  - train.seed=1
