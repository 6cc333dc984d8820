study: style=clearance
description: 'Fig. 7-8: foot clearance h - dh of 0.12 m vs 0.20 m at command (0.6,
  0)'
command: gaitlab sweep style=clearance robot=berkeley_humanoid train.total_timesteps=10000000
  train.stop_after_in_style=4 reuse=assets/robots/sole/berkeley_humanoid-forward-seed0
  reuse=assets/robots/sole/berkeley_humanoid-clearance_0.20-seed0 run.root=assets/robot-studies/sole
overrides:
- robot=berkeley_humanoid
- train.total_timesteps=10000000
- train.stop_after_in_style=4
jobs:
- name: clearance_0.12-seed0
  variant: clearance_0.12
  seed: 0
  overrides:
  - command=forward
  - style=paper
  - robot=berkeley_humanoid
  - train.total_timesteps=10000000
  - train.stop_after_in_style=4
  - train.seed=0
- name: clearance_0.20-seed0
  variant: clearance_0.20
  seed: 0
  overrides:
  - command=forward
  - style=clearance_0.20
  - robot=berkeley_humanoid
  - train.total_timesteps=10000000
  - train.stop_after_in_style=4
  - train.seed=0
