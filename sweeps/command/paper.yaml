description: "Fig. 4-6: the three velocity commands, one reference (0.12 m, 0.2, 0.84 s)"
overrides: [style=paper]
variants:
  forward: [command=forward]
  lateral: [command=lateral]
  diagonal_back: [command=diagonal_back]
