# For tests and smoke runs only: small nets and short rollouts, same algorithm.
name: tiny
n_steps: 64
batch_size: 64
n_epochs: 2
learning_rate: 0.0003
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
desired_kl: null
learning_rate_half_life: null  # samples: the rate halves every this many (off in the paper)
# SB3's early stop of an update's epochs (off in the paper), and observation normalization (not an SB3
# argument; gaitlab/normalization.py).
target_kl: null
std_half_life: null  # samples: the action std's ceiling halves every this many (off in the paper)
std_floor: null      # the action std never falls below this (off in the paper)
style_curriculum: null  # the asked style from the first sample
normalize_observations: false
policy_kwargs:
  net_arch:
    pi: [32, 32]
    vf: [32, 32]
  activation_fn: relu
  log_std_init: 0.0
