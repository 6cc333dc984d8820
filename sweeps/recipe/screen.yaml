description: "Recipe screening: PPO settings from scratch (style=paper, command=forward, sim=fast), each to 3 M samples"
overrides: [sim=fast, train.total_timesteps=3000000]
variants:
  paper: [ppo=paper]
  mb1024: [ppo=paper, ppo.batch_size=1024, ppo.n_epochs=5]
  mb1024-kl: [ppo=paper, ppo.batch_size=1024, ppo.n_epochs=5, ppo.desired_kl=0.01]
  mb1024-std: [ppo=paper, ppo.batch_size=1024, ppo.n_epochs=5, ppo.policy_kwargs.log_std_init=-1]
  paper-norm: [ppo=paper, ppo.normalize_observations=true]
  mb1024-norm: [ppo=paper, ppo.batch_size=1024, ppo.n_epochs=5, ppo.normalize_observations=true]
  mb1024-norm-tkl0.03: [ppo=paper, ppo.batch_size=1024, ppo.n_epochs=5, ppo.normalize_observations=true, ppo.target_kl=0.03]
