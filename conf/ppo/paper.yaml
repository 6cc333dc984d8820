# Sec. IV-A: 16 envs x 256 steps, minibatch 128, separate 512-512 ReLU nets, SB3 defaults otherwise.
# Keys are stable-baselines3's PPO keyword arguments, verbatim.
name: paper
n_steps: 256
batch_size: 128
n_epochs: 10
learning_rate: 0.0003
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
# Not an SB3 argument, and off in the paper: when set, the learning rate adapts after each update
# so that the update's mean approx_kl stays near it (docs/research/recipe.md, "The option: ppo.desired_kl=0.01").
desired_kl: null
learning_rate_half_life: null  # samples: the rate halves every this many (off in the paper)
# SB3's early stop of an update's epochs (off in the paper), and observation normalization (not an SB3
# argument; gaitlab/normalization.py).
target_kl: null
std_half_life: null  # samples: the action std's ceiling halves every this many (off in the paper)
std_floor: null      # the action std never falls below this (off in the paper)
style_curriculum: null  # the asked style from the first sample (the paper)
normalize_observations: false
policy_kwargs:
  net_arch:
    pi: [512, 512]
    vf: [512, 512]
  activation_fn: relu
  log_std_init: 0.0
