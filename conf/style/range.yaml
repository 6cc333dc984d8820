# One policy for many styles (docs/conditioning.md): each episode draws its style from these ranges,
# and the policy observes it. They hold the paper's styles (clearance 0.12 / 0.20 m, dh/h 0.2 / 0.3,
# T 0.72 / 0.84 s) with room on each side, and stay inside what Cassie's legs can do at 0.03 s steps.
name: range
clearance: [0.08, 0.22]              # m, peak foot height h - dh
double_support_ratio: [0.10, 0.35]   # dh / h
period: [0.66, 0.96]                 # s
observed: true
