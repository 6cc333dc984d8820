# Fig. 4-6, command 3.
name: diagonal_back
vx: -0.4
vy: -0.2
