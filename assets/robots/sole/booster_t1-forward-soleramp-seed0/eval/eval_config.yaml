style:
  name: paper
  clearance: 0.072
  double_support_ratio: 0.2
  period: 0.6507
  observed: false
command:
  name: forward
  vx: 0.4648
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
  name: booster_t1
  mjcf: null
  menagerie_model: booster_t1
  menagerie_entry: scene
  base_body: Trunk
  feet:
  - left_foot_link
  - right_foot_link
  foot_height_offset: 0.0
  foot_height_at: sole
  foot_height_ramp: null
  motors:
  - Left_Hip_Pitch
  - Left_Hip_Roll
  - Left_Hip_Yaw
  - Left_Knee_Pitch
  - Left_Ankle_Pitch
  - Left_Ankle_Roll
  - Right_Hip_Pitch
  - Right_Hip_Roll
  - Right_Hip_Yaw
  - Right_Knee_Pitch
  - Right_Ankle_Pitch
  - Right_Ankle_Roll
  kp:
  - 30.0
  - 30.0
  - 30.0
  - 30.0
  - 10.0
  - 10.0
  - 30.0
  - 30.0
  - 30.0
  - 30.0
  - 10.0
  - 10.0
  kd:
  - 3.0
  - 3.0
  - 3.0
  - 3.0
  - 3.0
  - 3.0
  - 3.0
  - 3.0
  - 3.0
  - 3.0
  - 3.0
  - 3.0
  nominal_targets:
  - -0.2
  - 0.0
  - 0.0
  - 0.4
  - -0.2
  - 0.0
  - -0.2
  - 0.0
  - 0.0
  - 0.4
  - -0.2
  - 0.0
  torque_limits: null
  action_limit: 1.0
  held_kp: 50.0
  held_kd: 3.0
  observed_joints:
  - Left_Hip_Pitch
  - Left_Hip_Roll
  - Left_Hip_Yaw
  - Left_Knee_Pitch
  - Left_Ankle_Pitch
  - Left_Ankle_Roll
  - Right_Hip_Pitch
  - Right_Hip_Roll
  - Right_Hip_Yaw
  - Right_Knee_Pitch
  - Right_Ankle_Pitch
  - Right_Ankle_Roll
  spring_joints: []
  hip_pitch_joints:
  - Left_Hip_Pitch
  - Right_Hip_Pitch
  home_base:
  - 0.0
  - 0.0
  - 0.665
  - 1.0
  - 0.0
  - 0.0
  - 0.0
  home_joints:
    Left_Shoulder_Roll:
    - -1.4
    Left_Elbow_Yaw:
    - -0.4
    Right_Shoulder_Roll:
    - 1.4
    Right_Elbow_Yaw:
    - 0.4
    Left_Hip_Pitch:
    - -0.2
    Left_Knee_Pitch:
    - 0.4
    Left_Ankle_Pitch:
    - -0.2
    Right_Hip_Pitch:
    - -0.2
    Right_Knee_Pitch:
    - 0.4
    Right_Ankle_Pitch:
    - -0.2
  min_base_height: 0.4
  max_base_height: 0.79
  nominal_base_height: 0.681
  leg_scale: 0.6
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
  name: booster_t1-forward-soleramp-seed0
  root: assets/robots/sole
