style:
  name: paper
  clearance: 0.1
  double_support_ratio: 0.2
  period: 0.667
  observed: false
command:
  name: forward
  vx: 0.5
  vy: 0.0
ablation:
  name: none
  imitation_weight: 0.5
  performance_weight: 0.5
  normalize_imitation: true
ppo:
  name: stable
  n_steps: 256
  batch_size: 1024
  n_epochs: 5
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  target_kl: 0.03
  desired_kl: null
  learning_rate_half_life: 1000000
  normalize_observations: true
  std_half_life: 1000000
  std_floor: 0.1
  style_curriculum:
  - 1000000
  - 2000000
  policy_kwargs:
    net_arch:
      pi:
      - 512
      - 512
      vf:
      - 512
      - 512
    activation_fn: relu
    log_std_init: 0.0
sim:
  name: fast
  timestep: 0.002
  control_period: 0.03
  integrator: implicitfast
  solver: null
  iterations: null
  ls_iterations: null
robot:
  name: berkeley_humanoid
  mjcf: null
  menagerie_model: berkeley_humanoid
  menagerie_entry: scene
  base_body: torso
  feet:
  - ll_faa
  - lr_faa
  foot_height_offset: 0.0
  foot_height_at: sole
  foot_height_ramp: null
  motors:
  - LL_HR
  - LL_HAA
  - LL_HFE
  - LL_KFE
  - LL_FFE
  - LL_FAA
  - LR_HR
  - LR_HAA
  - LR_HFE
  - LR_KFE
  - LR_FFE
  - LR_FAA
  kp:
  - 35.0
  - 35.0
  - 35.0
  - 35.0
  - 35.0
  - 1.0
  - 35.0
  - 35.0
  - 35.0
  - 35.0
  - 35.0
  - 1.0
  kd:
  - 1.5
  - 1.5
  - 1.5
  - 1.5
  - 1.5
  - 0.1
  - 1.5
  - 1.5
  - 1.5
  - 1.5
  - 1.5
  - 0.1
  nominal_targets:
  - -0.071
  - 0.103
  - -0.463
  - 0.983
  - -0.35
  - 0.126
  - 0.071
  - -0.103
  - -0.463
  - 0.983
  - -0.35
  - -0.126
  torque_limits: null
  action_limit: 0.5
  held_kp: 0.0
  held_kd: 0.0
  observed_joints:
  - LL_HR
  - LL_HAA
  - LL_HFE
  - LL_KFE
  - LL_FFE
  - LL_FAA
  - LR_HR
  - LR_HAA
  - LR_HFE
  - LR_KFE
  - LR_FFE
  - LR_FAA
  spring_joints: []
  hip_pitch_joints:
  - LL_HFE
  - LR_HFE
  home_base:
  - 0.0
  - 0.0
  - 0.515
  - 1.0
  - 0.0
  - 0.0
  - 0.0
  home_joints:
    LL_HR:
    - -0.071
    LL_HAA:
    - 0.103
    LL_HFE:
    - -0.463
    LL_KFE:
    - 0.983
    LL_FFE:
    - -0.35
    LL_FAA:
    - 0.126
    LR_HR:
    - 0.071
    LR_HAA:
    - -0.103
    LR_HFE:
    - -0.463
    LR_KFE:
    - 0.983
    LR_FFE:
    - -0.35
    LR_FAA:
    - -0.126
  min_base_height: 0.31
  max_base_height: 0.61
  nominal_base_height: 0.527
  leg_scale: 0.4477
dynamics:
  name: nominal
  friction: null
  mass_scale: null
  payload: null
  com_offset: null
  damping_scale: null
  gain_scale: null
  encoder_offset: null
  latency: null
  observation_noise: 0.0
  push_interval: null
  push_velocity: null
  push_force: null
  push_duration: 0.2
  push_recovery: null
  ramp: null
task:
  episode_steps: 600
  tracking_radius: 0.6
  truncate_target: false
  penalize_vertical_velocity: false
  resample_every: null
  stepping_pose: 0.0
  max_velocity_scale: null
  observe_path_offset: false
  observe_last_action: false
train:
  total_timesteps: 10000000
  seed: 0
  n_envs: 16
  threads: 1
  torch_threads: 1
  checkpoint_every: 204800
  eval_every: 262144
  eval_episodes_during: 5
  stop_after_in_style: 4
  eval_episodes: 10
  device: cpu
  tensorboard: false
run:
  name: berkeley_humanoid-playground_task-seed0
  root: assets/robots/sole
