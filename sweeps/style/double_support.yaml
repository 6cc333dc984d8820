description: "Fig. 9: double-support ratio dh/h of 0.2 vs 0.3 at command (0.6, 0)"
overrides: [command=forward]
variants:
  double_support_0.2: [style=paper]
  double_support_0.3: [style=double_support_0.3]
