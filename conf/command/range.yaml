# Each episode draws its velocity command from these ranges (the command is always observed).
# They hold the paper's three commands: (0.6, 0), (0, 0.3), (-0.4, -0.2) m/s.
name: range
vx: [-0.5, 0.8]   # m/s
vy: [-0.4, 0.4]   # m/s
