style:
  name: paper
  clearance: 0.1056
  double_support_ratio: 0.2
  period: 0.788
  observed: false
command:
  name: forward
  vx: 0.5628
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
  control_period: 0.02
  integrator: implicitfast
  solver: null
  iterations: null
  ls_iterations: null
robot:
  name: unitree_h1
  mjcf: null
  menagerie_model: unitree_h1
  menagerie_entry: scene
  base_body: pelvis
  feet:
  - left_ankle_link
  - right_ankle_link
  foot_height_offset: 0.07
  motors:
  - left_hip_yaw
  - left_hip_roll
  - left_hip_pitch
  - left_knee
  - left_ankle
  - right_hip_yaw
  - right_hip_roll
  - right_hip_pitch
  - right_knee
  - right_ankle
  kp:
  - 800.0
  - 800.0
  - 800.0
  - 800.0
  - 800.0
  - 800.0
  - 800.0
  - 800.0
  - 800.0
  - 800.0
  kd:
  - 20.0
  - 20.0
  - 20.0
  - 20.0
  - 20.0
  - 20.0
  - 20.0
  - 20.0
  - 20.0
  - 20.0
  nominal_targets:
  - 0.0
  - 0.0
  - -0.4
  - 0.8
  - -0.4
  - 0.0
  - 0.0
  - -0.4
  - 0.8
  - -0.4
  torque_limits: null
  action_limit: 0.3
  held_kp: 400.0
  held_kd: 20.0
  observed_joints:
  - left_hip_yaw
  - left_hip_roll
  - left_hip_pitch
  - left_knee
  - left_ankle
  - right_hip_yaw
  - right_hip_roll
  - right_hip_pitch
  - right_knee
  - right_ankle
  spring_joints: []
  hip_pitch_joints:
  - left_hip_pitch
  - right_hip_pitch
  home_base:
  - 0.0
  - 0.0
  - 0.98
  - 1.0
  - 0.0
  - 0.0
  - 0.0
  home_joints:
    left_hip_pitch:
    - -0.4
    left_knee:
    - 0.8
    left_ankle:
    - -0.4
    right_hip_pitch:
    - -0.4
    right_knee:
    - 0.8
    right_ankle:
    - -0.4
  min_base_height: 0.58
  max_base_height: 1.17
  nominal_base_height: 1.0
  leg_scale: 0.88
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
task:
  episode_steps: 600
  tracking_radius: 0.6
  truncate_target: false
  penalize_vertical_velocity: false
  resample_every: null
  stepping_pose: 0.0
  max_velocity_scale: null
  observe_path_offset: false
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
  name: unitree_h1-forward-pg-seed0
  root: assets/robots
