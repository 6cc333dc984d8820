# Fig. 7-8 (a): the paper's clearance.
name: clearance_0.12
clearance: 0.12
double_support_ratio: 0.2
period: 0.84
