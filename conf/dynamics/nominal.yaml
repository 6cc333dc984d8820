# The nominal model: no randomization, no pushes, perfect sensing (the paper's setting).
name: nominal
friction: null
mass_scale: null
payload: null
com_offset: null
damping_scale: null
gain_scale: null
encoder_offset: null
latency: null
observation_noise: 0.0
push_interval: null
push_velocity: null
push_force: null
push_duration: 0.2
push_recovery: null
ramp: null
