# Fig. 10 (a): faster stepping.
name: period_0.72
clearance: 0.12
double_support_ratio: 0.2
period: 0.72
