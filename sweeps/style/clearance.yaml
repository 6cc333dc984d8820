description: "Fig. 7-8: foot clearance h - dh of 0.12 m vs 0.20 m at command (0.6, 0)"
overrides: [command=forward]
variants:
  clearance_0.12: [style=paper]   # the paper's style is clearance 0.12 m: the same runs as the default
  clearance_0.20: [style=clearance_0.20]
