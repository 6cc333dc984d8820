# 500 Hz with MuJoCo's implicitfast integrator (15 physics steps per 0.03 s action): about 4x
# fewer physics steps than sim=paper. Its fidelity against 2 kHz is measured in docs/performance.md.
name: fast
timestep: 0.002         # s
control_period: 0.03    # s
integrator: implicitfast
solver: null
iterations: null
ls_iterations: null
