# Sec. IV-B: h - dh = 0.12 m, dh/h = 0.2, T = 28 policy steps = 0.84 s.
name: paper
clearance: 0.12             # m, peak foot height h - dh
double_support_ratio: 0.2   # dh / h
period: 0.84                # s
