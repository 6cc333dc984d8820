# Fig. 7-8 (b): higher foot clearance.
name: clearance_0.20
clearance: 0.20
double_support_ratio: 0.2
period: 0.84
