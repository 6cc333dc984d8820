description: "Robust recipe screening: dynamics=randomized from scratch (style=paper, command=forward), seed 0, to twice the nominal recipe's samples to walk (docs/robustness.md)"
overrides: [dynamics=randomized, train.total_timesteps=4194304]
variants:
  # Today's dynamics=randomized from scratch sways at 0.19-0.26 m/s of velocity error on the nominal
  # model (assets/robust/). The ramp learns to walk first (nominal draws until 1 M samples, the full
  # ranges from 3 M); the last action tells the policy the targets that latency still holds.
  ramp1Mto3M: ["dynamics.ramp=[1000000,3000000]"]
  ramp1Mto3M-last-action: ["dynamics.ramp=[1000000,3000000]", task.observe_last_action=true]
  last-action: [task.observe_last_action=true]
