# Fig. 4-6, command 1.
name: forward
vx: 0.6   # m/s
vy: 0.0
