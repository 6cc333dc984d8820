study: ablation=imitation
description: 'Fig. 11: does the imitation reward help at all?'
command: gaitlab sweep ablation=imitation train.total_timesteps=3145728 reuse=assets/recipe/study-screen2/stable-stdhalf1M-lrhalf1M-seed0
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
- name: no_imitation-seed0
  variant: no_imitation
  seed: 0
  overrides:
  - ablation=no_imitation
  - train.total_timesteps=3145728
  - train.seed=0
- name: none-seed1
  variant: none
  seed: 1
  overrides:
  - ablation=none
  - train.total_timesteps=3145728
  - train.seed=1
- name: no_imitation-seed1
  variant: no_imitation
  seed: 1
  overrides:
  - ablation=no_imitation
  - train.total_timesteps=3145728
  - train.seed=1
