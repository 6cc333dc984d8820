# Sec. III-A: 2 kHz physics, one action per 0.03 s (60 physics steps). null keeps the model's own setting.
name: paper
timestep: 0.0005        # s
control_period: 0.03    # s
integrator: null        # Euler in both Cassie models
solver: null
iterations: null
ls_iterations: null
