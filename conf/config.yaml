# gaitlab's root config: one option per group, then the sections that are not groups.
# Every value here can be overridden on the command line, e.g. `train.seed=3`.
defaults:
  - style: paper
  - command: forward
  - ablation: none
  - ppo: stable                 # gaitlab's recipe; ppo=paper sim=paper is the paper's algorithm exactly
  - sim: fast
  - robot: cassie
  - dynamics: nominal            # dynamics=randomized: domain randomization and pushes (docs/robustness.md)
  - _self_

task:
  episode_steps: 600           # truncation, control steps (18 s at 0.03 s)
  tracking_radius: 0.6         # m, plus |v_c|: allowed distance to the commanded path (eq. 9)
  truncate_target: false       # true: the authors' integer-truncated target (a bug that loosens eq. 9)
  penalize_vertical_velocity: false  # true: the authors' code adds v_z^2 to the velocity error (eq. 5)
  resample_every: null         # control steps between new draws of a ranged style/command; null = once per episode
  stepping_pose: 0.0           # rad: each hip pitch spread by this at reset, the foot that swings first behind
                               # (Sec. IV-A's stepping pose, not in the authors' code); 0 = the standing pose
  max_velocity_scale: null     # m/s: eq. 5 divides the velocity error by s^2, s = max(0.1, |v_c|/sqrt 2); a value caps
                               # s, so sway weighs as much at a fast command as at a slow one; null = the paper's
  observe_path_offset: false   # true: 2 more observations, the commanded path's x-y minus the pelvis's (m), so
                               # the policy sees the drift that eq. 9 terminates on (the paper's observes no position)
  observe_last_action: false   # true: one more observation per motor, the last action's PD target offsets (rad),
                               # which under dynamics.latency the targets in effect lag (the paper's observes none)

train:
  total_timesteps: 5000000     # the recipe first walked at 2.1-2.4 M samples in 3 seeds (docs/results.md); the authors': 4e7
  seed: 0
  n_envs: 16
  threads: null                # physics threads; null = all cores
  torch_threads: 1             # PPO update threads; null = all cores. 2 is ~25% faster on an idle
                               # machine and many times slower on a busy one (docs/performance.md)
  checkpoint_every: 204800     # samples between checkpoints (50 updates of 4096); the newest 3 are kept
  eval_every: 262144           # samples between evaluations during training (eval.csv, best/); 0 = none
  eval_episodes_during: 5      # deterministic episodes per evaluation during training
  stop_after_in_style: null    # K: end the run once K evaluations in a row walked in style; null = never
  eval_episodes: 10            # deterministic evaluation at the end of training; 0 = none
  device: cpu
  tensorboard: false           # true: SB3's TensorBoard logs in RUN/tensorboard too (tensorboard --logdir runs/);
                               # needs the tensorboard package (pip install -e '.[tensorboard]' in a checkout)

run:
  name: null                   # null = <style>-<command>-<ablation>-<timestamp>
  root: runs
