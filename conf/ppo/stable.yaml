# gaitlab's default recipe (docs/results.md, "The recipe study"): the paper's PPO with observation
# normalization, 4 minibatches of 1024 x 5 epochs (20 Adam steps per update instead of 320) and
# SB3's early stop of an update's epochs once a minibatch's approx. KL passes 1.5 x 0.03.
# ppo=paper is the paper's algorithm unchanged.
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
desired_kl: null
learning_rate_half_life: null  # samples: the rate halves every this many (off in the paper)
target_kl: 0.03
std_half_life: null  # samples: the action std's ceiling halves every this many (off: it destabilized, docs/results.md)
std_floor: null      # the action std never falls below this
normalize_observations: true
policy_kwargs:
  net_arch:
    pi: [512, 512]
    vf: [512, 512]
  activation_fn: relu
  log_std_init: 0.0
