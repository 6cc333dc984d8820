style:
  name: clearance_0.20
  clearance: 0.2
  double_support_ratio: 0.2
  period: 0.84
  observed: false
command:
  name: forward
  vx: 0.6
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
  name: cassie
  mjcf: null
  menagerie_model: agility_cassie
  menagerie_entry: scene
  foot_height_offset: 0.055
  kp:
  - 100.0
  - 100.0
  - 88.0
  - 96.0
  - 50.0
  kd:
  - 10.0
  - 10.0
  - 8.0
  - 9.6
  - 5.0
  nominal_targets:
  - 0.0045
  - 0.0
  - 0.4973
  - -1.1997
  - -1.5968
  action_limit: 1.0
task:
  episode_steps: 600
  min_pelvis_height: 0.6
  max_pelvis_height: 1.2
  tracking_radius: 0.6
  nominal_pelvis_height: 1.03
  truncate_target: false
  penalize_vertical_velocity: false
  resample_every: null
  stepping_pose: 0.0
  max_velocity_scale: null
  observe_path_offset: false
train:
  total_timesteps: 4194304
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
  name: clearance_0.20-curriculum1Mto2M-seed0
  root: assets/recipe/style-screen
