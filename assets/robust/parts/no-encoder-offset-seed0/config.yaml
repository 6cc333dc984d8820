style:
  name: paper
  clearance: 0.12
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
  base_body: cassie-pelvis
  feet:
  - left-foot
  - right-foot
  foot_height_offset: 0.055
  foot_height_at: origin
  foot_height_ramp: null
  motors:
  - left-hip-roll
  - left-hip-yaw
  - left-hip-pitch
  - left-knee
  - left-foot
  - right-hip-roll
  - right-hip-yaw
  - right-hip-pitch
  - right-knee
  - right-foot
  kp:
  - 100.0
  - 100.0
  - 88.0
  - 96.0
  - 50.0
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
  - 0.0045
  - 0.0
  - 0.4973
  - -1.1997
  - -1.5968
  torque_limits: null
  action_limit: 1.0
  held_kp: 0.0
  held_kd: 0.0
  observed_joints:
  - left-hip-roll
  - left-hip-yaw
  - left-hip-pitch
  - left-knee
  - left-shin
  - left-tarsus
  - left-foot
  - right-hip-roll
  - right-hip-yaw
  - right-hip-pitch
  - right-knee
  - right-shin
  - right-tarsus
  - right-foot
  spring_joints:
  - left-shin
  - right-shin
  hip_pitch_joints:
  - left-hip-pitch
  - right-hip-pitch
  home_base:
  - 0.0
  - 0.0
  - 1.0059301
  - 1.0
  - 0.0
  - 0.0
  - 0.0
  home_joints:
    left-hip-roll:
    - 0.00449956
    left-hip-yaw:
    - 0.0
    left-hip-pitch:
    - 0.497301
    left-achilles-rod:
    - 0.97861
    - -0.0164104
    - 0.0177766
    - -0.204298
    left-knee:
    - -1.1997
    left-shin:
    - 0.0
    left-tarsus:
    - 1.42671
    left-heel-spring:
    - -2.25907e-06
    left-foot-crank:
    - -1.52439
    left-plantar-rod:
    - 1.50645
    left-foot:
    - -1.59681
    right-hip-roll:
    - -0.00449956
    right-hip-yaw:
    - 0.0
    right-hip-pitch:
    - 0.497301
    right-achilles-rod:
    - 0.97874
    - 0.0038687
    - -0.0151572
    - -0.204509
    right-knee:
    - -1.1997
    right-shin:
    - 0.0
    right-tarsus:
    - 1.42671
    right-heel-spring:
    - 0.0
    right-foot-crank:
    - -1.52439
    right-plantar-rod:
    - 1.50645
    right-foot:
    - -1.59681
  min_base_height: 0.6
  max_base_height: 1.2
  nominal_base_height: 1.03
  leg_scale: 1.0
dynamics:
  name: randomized
  friction:
  - 0.4
  - 1.0
  mass_scale:
  - 0.9
  - 1.1
  payload:
  - -1.0
  - 1.0
  com_offset: 0.01
  damping_scale:
  - 0.5
  - 2.0
  gain_scale:
  - 0.9
  - 1.1
  encoder_offset: null
  latency:
  - 0
  - 15
  observation_noise: 1.0
  push_interval:
  - 5.0
  - 10.0
  push_velocity:
  - 0.1
  - 2.0
  push_force: null
  push_duration: 0.2
  push_recovery: 1.0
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
  total_timesteps: 2883584
  seed: 0
  n_envs: 16
  threads: 1
  torch_threads: 1
  checkpoint_every: 204800
  eval_every: 262144
  eval_episodes_during: 5
  stop_after_in_style: null
  eval_episodes: 10
  device: cpu
  tensorboard: false
run:
  name: no-encoder-offset-seed0
  root: assets/robust/parts
