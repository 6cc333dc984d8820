# Fig. 4-6, command 2.
name: lateral
vx: 0.0
vy: 0.3
