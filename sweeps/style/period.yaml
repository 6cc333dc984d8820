description: "Fig. 10: gait period T of 0.84 s vs 0.72 s at command (0.6, 0)"
overrides: [command=forward]
variants:
  period_0.84: [style=paper]
  period_0.72: [style=period_0.72]
