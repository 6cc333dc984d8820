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
policy_kwargs:
  net_arch:
    pi: [32, 32]
    vf: [32, 32]
  activation_fn: relu
  log_std_init: 0.0
