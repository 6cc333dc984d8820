# gaitlab's default recipe (docs/results.md, "The recipe study"): the paper's PPO with observation
# normalization, 4 minibatches of 1024 x 5 epochs (20 Adam steps per update instead of 320), SB3's
# early stop of an update's epochs once a minibatch's approx. KL passes 1.5 x 0.03, and a ceiling on
# the action std and a learning rate that both halve every 1 M samples (the std down to 0.1): the
# wide std explores into the reference's gait, the narrow one lets it track the velocity, and the
# rate shrinks with it so that each update moves the policy by about as much relative to its std.
# A style curriculum trains the paper's style first and moves to the asked one between 1 M and 2 M
# samples, so that a style far from the paper's (clearance 0.20 m, dh/h 0.3) is not learned as a
# gait that touches down twice per swing; for the paper's style it changes nothing.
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
desired_kl: null    # the rate adapts to this KL per update (rsl_rl's rule); null: off
learning_rate_half_life: 1000000  # samples: the rate halves every this many (null: constant, as in the paper)
target_kl: 0.03
std_half_life: 1000000  # samples: the action std's ceiling halves every this many (null: no ceiling)
std_floor: 0.1       # the action std never falls below this
style_curriculum: [1000000, 2000000]  # samples: the paper's style until 1 M, then moving linearly to the
                                      # asked one by 2 M (gaitlab.curriculum; docs/results.md, "The style recipe")
normalize_observations: true
policy_kwargs:
  net_arch:
    pi: [512, 512]
    vf: [512, 512]
  activation_fn: relu
  log_std_init: 0.0
