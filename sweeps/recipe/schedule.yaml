description: "Schedule screening: the std ceiling and learning rate halving every 0.75 M samples instead of 1 M (style=paper, command=forward), to about 4 M samples"
overrides: [style=paper, train.total_timesteps=4194304, train.stop_after_in_style=4]
variants:
  # The default's paper style is in style one evaluation after its old runs walked (median 2.36 M
  # samples against 2.10 M, docs/results.md): its velocity error is what lags, and it falls as the
  # std ceiling and the rate halve. Halving sooner tests whether it falls sooner.
  # (The default's own runs are assets/styles/paper-seed0..2: reuse= them.)
  paper-half1M: []
  paper-half750k: [ppo.std_half_life=750000, ppo.learning_rate_half_life=750000]
