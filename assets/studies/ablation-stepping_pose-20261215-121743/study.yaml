study: ablation=stepping_pose
description: 'Sec. IV-A: does a stepping pose at reset (first swing foot behind) speed
  up learning?'
command: gaitlab sweep ablation=stepping_pose train.total_timesteps=3145728 train.stop_after_walking=1
  reuse=assets/recipe/study-screen2/stable-stdhalf1M-lrhalf1M-seed0 reuse=assets/recipe/default-seed1
  run.root=assets/studies --launcher local --threads-per-job 1
overrides:
- train.total_timesteps=3145728
- train.stop_after_walking=1
jobs:
- name: none-seed0
  variant: none
  seed: 0
  overrides:
  - ablation=none
  - train.total_timesteps=3145728
  - train.stop_after_walking=1
  - train.seed=0
- name: stepping_pose-seed0
  variant: stepping_pose
  seed: 0
  overrides:
  - task.stepping_pose=0.15
  - train.total_timesteps=3145728
  - train.stop_after_walking=1
  - train.seed=0
- name: none-seed1
  variant: none
  seed: 1
  overrides:
  - ablation=none
  - train.total_timesteps=3145728
  - train.stop_after_walking=1
  - train.seed=1
- name: stepping_pose-seed1
  variant: stepping_pose
  seed: 1
  overrides:
  - task.stepping_pose=0.15
  - train.total_timesteps=3145728
  - train.stop_after_walking=1
  - train.seed=1
