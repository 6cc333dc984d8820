study: style=period
description: 'Fig. 10: gait period T of 0.84 s vs 0.72 s at command (0.6, 0)'
command: gaitlab sweep style=period robot=berkeley_humanoid train.total_timesteps=10000000
  train.stop_after_in_style=4 reuse=assets/robots/sole/berkeley_humanoid-forward-seed0
  reuse=assets/robots/sole/berkeley_humanoid-period_0.72-seed0 run.root=assets/robot-studies/sole
overrides:
- robot=berkeley_humanoid
- train.total_timesteps=10000000
- train.stop_after_in_style=4
jobs:
- name: period_0.84-seed0
  variant: period_0.84
  seed: 0
  overrides:
  - command=forward
  - style=paper
  - robot=berkeley_humanoid
  - train.total_timesteps=10000000
  - train.stop_after_in_style=4
  - train.seed=0
- name: period_0.72-seed0
  variant: period_0.72
  seed: 0
  overrides:
  - command=forward
  - style=period_0.72
  - robot=berkeley_humanoid
  - train.total_timesteps=10000000
  - train.stop_after_in_style=4
  - train.seed=0
