description: "What domain randomization and pushes cost in learning and buy in robustness (then gaitlab eval RUN --robustness per run)"
seeds: 2                     # a claim about robustness needs more than one seed
variants:
  nominal: [dynamics=nominal]
  randomized: [dynamics=randomized]
