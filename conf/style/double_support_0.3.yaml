# Fig. 9 (b): longer double support.
name: double_support_0.3
clearance: 0.12
double_support_ratio: 0.3
period: 0.84
