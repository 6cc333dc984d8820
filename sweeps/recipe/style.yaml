description: "Style recipe screening: from scratch to about 4 M samples, seed 0, at the two styles the old default missed (clearance 0.20 m; dh/h 0.3)"
overrides: [train.total_timesteps=4194304]
variants:
  # The style curriculum (gaitlab.curriculum): the paper's style until 1 M samples, then moving
  # linearly to the asked one, reached at 2 M. No curriculum is the old default (docs/results.md).
  clearance_0.20-none: [style=clearance_0.20, ppo.style_curriculum=null]
  clearance_0.20-curriculum1Mto2M: [style=clearance_0.20, "ppo.style_curriculum=[1000000,2000000]"]
  double_support_0.3-none: [style=double_support_0.3, ppo.style_curriculum=null]
  double_support_0.3-curriculum1Mto2M: [style=double_support_0.3, "ppo.style_curriculum=[1000000,2000000]"]
