description: "Which part of dynamics=randomized stalls the nominal velocity error at 0.2 m/s: each part left out in turn (style=paper, command=forward), from scratch, seed 0"
overrides: [dynamics=randomized, train.total_timesteps=2883584]
variants:
  # Every run of dynamics=randomized so far survives on the nominal model but misses the command by
  # 0.17-0.26 m/s from 1.5 M samples on (docs/robustness.md), even while dynamics.ramp kept the draws
  # near nominal. The budget is one evaluation past the nominal recipe's slowest first walk (2.62 M).
  no-noise: [dynamics.observation_noise=0]
  no-latency: [dynamics.latency=null]
  no-pushes: [dynamics.push_interval=null, dynamics.push_velocity=null, dynamics.push_recovery=null]
  model-only: [dynamics.observation_noise=0, dynamics.latency=null, dynamics.encoder_offset=null,
               dynamics.push_interval=null, dynamics.push_velocity=null, dynamics.push_recovery=null]
  # The model draws alone did not stall (0.139 m/s at 2.10 M and falling), and the encoder offsets are in
  # every run that stalled: without them, and with them alone beside the model draws.
  no-encoder-offset: [dynamics.encoder_offset=null]
  model-and-offsets: [dynamics.observation_noise=0, dynamics.latency=null,
                      dynamics.push_interval=null, dynamics.push_velocity=null, dynamics.push_recovery=null]
  # The report's goals ask for kicks, latency, friction and mass, not sensor errors: the model draws
  # with pushes, and with pushes and latency.
  model-and-pushes: [dynamics.observation_noise=0, dynamics.latency=null, dynamics.encoder_offset=null]
  no-sensor-errors: [dynamics.observation_noise=0, dynamics.encoder_offset=null]
